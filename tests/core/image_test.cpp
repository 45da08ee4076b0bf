// PNG writing (libpng) and reading (stb_image) agree byte for byte, for every channel count.
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/image.h"

using namespace facerig;

TEST(Image, PngRoundTripKeepsEveryByteForOneToFourChannels) {
  for (int channels = 1; channels <= 4; ++channels) {
    Image a;
    a.width = 5;
    a.height = 3;
    a.channels = channels;
    for (int i = 0; i < a.width * a.height * channels; ++i) a.pixels.push_back(std::uint8_t((i * 37 + 11) % 256));
    const std::vector<std::uint8_t> png = encode_png(a);
    ASSERT_GT(png.size(), 8u);
    EXPECT_EQ(png[1], 'P');
    const Image b = decode_image(png.data(), png.size(), "round trip");
    EXPECT_EQ(b.width, 5);
    EXPECT_EQ(b.height, 3);
    EXPECT_EQ(b.channels, channels);
    EXPECT_EQ(b.pixels, a.pixels) << channels << " channels";
  }
}

TEST(Image, EncodingAnInconsistentImageIsRefused) {
  Image a;
  a.width = 4;
  a.height = 4;
  a.channels = 3;
  a.pixels.assign(10, 0);  // 48 expected
  EXPECT_THROW(encode_png(a), Error);
}
