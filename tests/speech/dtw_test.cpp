// Dynamic time warping on literal one-dimensional sequences: the path, and a pause one
// sequence holds between two "words" that the other does not.
#include <gtest/gtest.h>

#include <limits>

#include "core/error.h"
#include "speech/dtw.h"
#include "test_support.h"

using namespace facerig;

namespace {

Eigen::MatrixXf column(std::initializer_list<float> v) {
  Eigen::MatrixXf m(Eigen::Index(v.size()), 1);
  Eigen::Index i = 0;
  for (float x : v) m(i++, 0) = x;
  return m;
}

// The rows of A the path pairs with row j of B (the last one, where several are).
std::vector<int> a_of_b(const speech::DtwPath& p, int m) {
  std::vector<int> a(std::size_t(m), -1);
  for (const auto& [i, j] : p.steps) a[std::size_t(j)] = i;
  return a;
}

}  // namespace

TEST(Dtw, AStretchedCopyIsPairedWithItsOwnValues) {
  const auto A = column({0, 0, 5, 5, 9});
  const auto B = column({0, 0, 0, 0, 5, 5, 5, 5, 9, 9});
  const speech::DtwPath p = speech::dtw(A, B);
  const std::vector<int> a = a_of_b(p, 10);
  for (int j = 0; j < 10; ++j) EXPECT_EQ(A(a[std::size_t(j)], 0), B(j, 0)) << "B's row " << j;  // every row with its own value
  EXPECT_NEAR(p.cost, 0, 1e-6);
  EXPECT_EQ(p.steps.front(), std::make_pair(0, 0));
  EXPECT_EQ(p.steps.back(), std::make_pair(4, 9));
}

TEST(Dtw, APauseBetweenWordsIsHeldOnTheWordBefore) {
  // A: a word of 0s, a word of 10s. B: the same, with a pause (7s: nearer the second word than
  // the first) between them. Plain, the pause goes to the second word, which then starts
  // early; with A allowed to pause at its first word's last frame, the pause is held there.
  const auto A = column({0, 0, 0, 10, 10, 10});
  const auto B = column({0, 0, 0, 7, 7, 7, 7, 7, 10, 10, 10});
  const std::vector<int> plain = a_of_b(speech::dtw(A, B), 11);
  EXPECT_EQ(plain[3], 3);  // the pause's first frame on the second word
  speech::DtwPauses pauses;
  pauses.a_may_pause = {false, false, true, false, false, false};
  constexpr float inf = std::numeric_limits<float>::infinity();
  pauses.b_pause_cost = {inf, inf, inf, 0.1f, 0.1f, 0.1f, 0.1f, 0.1f, inf, inf, inf};
  const std::vector<int> held = a_of_b(speech::dtw(A, B, {}, pauses), 11);
  EXPECT_EQ(held, (std::vector<int>{0, 1, 2, 2, 2, 2, 2, 2, 3, 4, 5}));
  // The pause vectors must match the sequences.
  pauses.b_pause_cost.pop_back();
  EXPECT_NE(test::error_of([&] { speech::dtw(A, B, {}, pauses); }).find("pause vectors"), std::string::npos);
}

TEST(Dtw, TheSlopeLimitKeepsASequenceFromPassingOverAStretchOfTheOther) {
  // A holds a stretch (the 3s) that B lacks: unlimited, the path pairs all of it with B's last
  // 0 or first 9; with runs of at most two rows it must spread it over B's frames.
  const auto A = column({0, 0, 0, 3, 3, 3, 3, 9, 9, 9});
  const auto B = column({0, 0, 0, 0, 0, 9, 9, 9, 9, 9});
  auto longest_run = [](const speech::DtwPath& p) {
    int best = 1, run = 1;
    for (std::size_t s = 1; s < p.steps.size(); ++s) {
      const bool straight = p.steps[s].first == p.steps[s - 1].first || p.steps[s].second == p.steps[s - 1].second;
      run = straight ? run + 1 : 1;
      best = std::max(best, run);
    }
    return best;  // cells in a row along one row or column
  };
  const speech::DtwPath plain = speech::dtw(A, B);
  EXPECT_GE(longest_run(plain), 4);
  speech::DtwOptions o;
  o.max_run = 2;
  const speech::DtwPath limited = speech::dtw(A, B, o);
  EXPECT_LE(longest_run(limited), 2);
  EXPECT_EQ(limited.steps.front(), std::make_pair(0, 0));
  EXPECT_EQ(limited.steps.back(), std::make_pair(9, 9));
  for (std::size_t s = 1; s < limited.steps.size(); ++s) {  // one cell at a time, never back
    const int di = limited.steps[s].first - limited.steps[s - 1].first, dj = limited.steps[s].second - limited.steps[s - 1].second;
    EXPECT_TRUE((di == 0 || di == 1) && (dj == 0 || dj == 1) && di + dj > 0) << s;
  }
  // Lengths the limit cannot join (more than twice apart) fall back on no path: an error.
  EXPECT_NE(test::error_of([&] { speech::dtw(column({0, 1, 2}), column({0, 0, 1, 1, 1, 2, 2, 2}), o); }).find("slope"),
            std::string::npos);
}
