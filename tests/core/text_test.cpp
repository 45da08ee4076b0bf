// Splitting text: CSV fields keep their positions, word lists drop the empties.
#include <gtest/gtest.h>

#include "core/text.h"

using namespace facerig;

TEST(Text, SplitKeepsEmptyItemsAndSplitTrimmedDropsThem) {
  using V = std::vector<std::string_view>;
  EXPECT_EQ(split("a,,b", ','), (V{"a", "", "b"}));
  EXPECT_EQ(split("", ','), (V{""}));
  EXPECT_EQ(split("a, b,", ','), (V{"a", " b", ""}));
  EXPECT_EQ(split_trimmed(" a , ,b ,", ','), (V{"a", "b"}));
  EXPECT_TRUE(split_trimmed("  ", ',').empty());
}
