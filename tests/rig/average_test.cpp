// The average expression base: averaging one rig returns it, a scaled and turned copy of a
// rig averages to the same shapes at the mean size, mismatched rigs are refused.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "core/files.h"
#include "rig/average.h"
#include "rig/build.h"
#include "rig/rig.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;
using facerig::test::error_of;

using facerig::test::worst;

TEST(RigAverage, OneRigAveragesToItself) {
  const rig::Rig& r = test::sample_rig();
  const auto avg = rig::average_rigs({r}, {"s1"});
  EXPECT_LT(worst(avg.rig.neutral.V, r.neutral.V), 1e-9);
  ASSERT_EQ(avg.rig.shapes.size(), r.shapes.size());
  for (std::size_t k = 0; k < r.shapes.size(); ++k) {
    EXPECT_EQ(avg.rig.shapes[k].name, r.shapes[k].name);
    EXPECT_LT(worst(avg.rig.shapes[k].D, r.shapes[k].D), 1e-9);
  }
  EXPECT_EQ(avg.rig.neutral.units, "mm");
}

TEST(RigAverage, ScaledTurnedCopyAveragesToTheSameShapesAtTheMeanSize) {
  const rig::Rig& a = test::sample_rig();
  // b: the same person twice as large, turned 30 degrees and moved, in cm.
  rig::Rig b = a;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5236, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  b.neutral.V = ((2.0 * a.neutral.V * R.transpose()).rowwise() + Eigen::RowVector3d(40, -7, 300)) / 10.0;
  for (auto& s : b.shapes) s.D = 2.0 * s.D * R.transpose() / 10.0;
  b.neutral.units = "cm";
  b.shapes.pop_back();  // b lacks the last shape: it comes from a alone
  const auto avg = rig::average_rigs({a, b}, {"a", "b"});
  // The mean size is 1.5 times a's; shapes keep a's orientation (the first rig leads).
  const Eigen::RowVector3d c = a.neutral.V.colwise().mean();
  const Eigen::MatrixXd expect = ((a.neutral.V.rowwise() - c) * 1.5).rowwise() + c;
  const Eigen::RowVector3d c_avg = avg.rig.neutral.V.colwise().mean();
  EXPECT_LT(worst(avg.rig.neutral.V.rowwise() - c_avg, expect.rowwise() - c), 1e-6);
  ASSERT_EQ(avg.rig.shapes.size(), a.shapes.size());
  for (std::size_t k = 0; k < a.shapes.size(); ++k) {
    const double f = 1.5;  // a's shape at the mean size, whether b has it or not
    EXPECT_LT(worst(avg.rig.shapes[k].D, f * a.shapes[k].D), 1e-6) << a.shapes[k].name;
  }
  EXPECT_EQ(avg.report["shapes"][a.shapes.back().name]["people"], 1);
  EXPECT_NEAR(avg.report["people"]["a"]["scale"].get<double>(), 1.5, 1e-9);
  EXPECT_NEAR(avg.report["people"]["b"]["scale"].get<double>(), 0.75, 1e-9);  // after cm -> mm
  EXPECT_LT(avg.report["shapes"]["joy"]["difference_from_average"]["b"]["mean_mm"].get<double>(), 1e-6);
}

TEST(RigAverage, MismatchedRigsAreClearErrors) {
  rig::Rig small = test::sample_rig();
  small.neutral.V.conservativeResize(100, 3);
  const auto e = error_of([&] { rig::average_rigs({test::sample_rig(), small}, {"s1", "odd"}); });
  EXPECT_NE(e.find("odd"), std::string::npos) << e;
  EXPECT_NE(e.find("template topology"), std::string::npos) << e;
  rig::Rig bare = test::sample_rig();
  bare.shapes.clear();
  EXPECT_NE(error_of([&] { rig::average_rigs({bare}, {"bare"}); }).find("no shapes"), std::string::npos);
}

TEST(RigAverageCli, BuildAverageOfRigsWritesARigAndAReport) {
  const fs::path dir = test::scratch("rig_average_cli");
  rig::write_rig(dir / "a.glb", test::sample_rig());
  rig::write_rig(dir / "b.glb", test::sample_rig());
  const auto r = test::run_cli("build --average '" + (dir / "a.glb").string() + "' '" + (dir / "b.glb").string() +
                               "' -o '" + (dir / "avg.glb").string() + "' --report '" + (dir / "avg.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const rig::Rig avg = rig::read_rig(dir / "avg.glb");
  EXPECT_EQ(avg.shapes.size(), test::sample_rig().shapes.size());
  EXPECT_LT(worst(avg.shapes[0].D, test::sample_rig().shapes[0].D), 1e-5);  // float32 in the GLB
  const auto j = nlohmann::json::parse(read_file(dir / "avg.json"));
  EXPECT_TRUE(j["people"].contains("a") && j["people"].contains("b")) << j.dump();
  const auto both = test::run_cli("build '" + dir.string() + "' --average '" + (dir / "a.glb").string() + "' -o '" +
                                  (dir / "x.glb").string() + "'");
  EXPECT_NE(both.exit_code, 0);
}
