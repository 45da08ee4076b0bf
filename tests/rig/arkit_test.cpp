// ARKit names, the mapping of ICT-FaceKit's names onto them, and Live Link Face takes.
#include <gtest/gtest.h>

#include <set>

#include "rig/arkit.h"
#include "test_support.h"

using namespace facerig;
using facerig::test::error_of;

TEST(Arkit, TheFiftyTwoNamesInApplesOrder) {
  const auto& n = rig::arkit_names();
  EXPECT_EQ(std::set<std::string_view>(n.begin(), n.end()).size(), 52u);
  EXPECT_EQ(n.front(), "eyeBlinkLeft");
  EXPECT_EQ(n[7], "eyeBlinkRight");
  EXPECT_EQ(n[14], "jawForward");
  EXPECT_EQ(n[17], "jawOpen");
  EXPECT_EQ(n[43], "browInnerUp");
  EXPECT_EQ(n[46], "cheekPuff");
  EXPECT_EQ(n.back(), "tongueOut");
  EXPECT_EQ(rig::arkit_index("EyeBlinkLeft"), 0);  // Live Link Face's capitalised column
  EXPECT_EQ(rig::arkit_index("jawOpen"), 17);
  EXPECT_EQ(rig::arkit_index("jawopen"), -1);
  EXPECT_EQ(rig::arkit_index("eyeBlink_L"), -1);
}

TEST(Arkit, IctNamesMapAndUnsidedShapesSumTheirHalves) {
  auto shape = [](const char* name, double x) {
    return MorphTarget{name, Eigen::MatrixXd::Constant(2, 3, x)};
  };
  const std::vector<MorphTarget> ict = {shape("eyeBlink_L", 1), shape("eyeBlink_R", 2), shape("browInnerUp_L", 3),
                                        shape("browInnerUp_R", 4), shape("jawOpen", 5), shape("mouthLeft", 6),
                                        shape("PupilDilate_L", 7), shape("mode_1", 8)};
  const rig::ArkitShapes a = rig::arkit_shapes(ict, 2);
  ASSERT_EQ(a.shapes.size(), 52u);
  auto at = [&](const char* name) { return std::size_t(rig::arkit_index(name)); };
  EXPECT_EQ(a.shapes[at("eyeBlinkLeft")].D(0, 0), 1);
  EXPECT_EQ(a.shapes[at("eyeBlinkRight")].D(1, 2), 2);
  EXPECT_EQ(a.shapes[at("browInnerUp")].D(0, 1), 7);
  EXPECT_EQ(a.from[at("browInnerUp")], "browInnerUp_L+browInnerUp_R");
  EXPECT_EQ(a.shapes[at("jawOpen")].D(0, 0), 5);
  EXPECT_EQ(a.shapes[at("mouthLeft")].D(0, 0), 6);
  EXPECT_EQ(a.shapes[at("tongueOut")].D.norm(), 0);
  EXPECT_EQ(a.missing.size(), 52u - 5);  // all but the five found
  for (const auto& s : a.shapes) EXPECT_EQ(s.D.rows(), 2);
  EXPECT_NE(error_of([&] { rig::arkit_shapes(ict, 3); }).find("eyeBlink_L has 2 rows"), std::string::npos);
}

TEST(Arkit, ALiveLinkFaceTakeBecomesKeys) {
  const std::string csv =
      "\xEF\xBB\xBFTimecode,BlendShapeCount,EyeBlinkLeft,JawOpen,HeadYaw\r\n"
      "10:00:00:00.000,61,0.1,0.0,0.3\r\n"
      "10:00:00:30.000,61,0.5,0.25,0.3\r\n"
      "10:00:01:15.500,61,1,1,0\r\n";
  const auto keys = rig::parse_arkit_csv(csv, "take.csv", 60);
  ASSERT_EQ(keys.size(), 3u);
  EXPECT_DOUBLE_EQ(keys[0].time, 0);
  EXPECT_DOUBLE_EQ(keys[1].time, 0.5);
  EXPECT_NEAR(keys[2].time, 1 + 15.5 / 60, 1e-9);
  ASSERT_EQ(keys[1].weights.size(), 2u);  // HeadYaw is not a blendshape
  EXPECT_EQ(keys[1].weights[0].first, "eyeBlinkLeft");
  EXPECT_DOUBLE_EQ(keys[1].weights[1].second, 0.25);
}

TEST(Arkit, ABrokenTakeIsRefusedNamingRowAndColumn) {
  auto err = [](const std::string& csv) { return error_of([&] { rig::parse_arkit_csv(csv, "take.csv"); }); };
  EXPECT_NE(err("").find("take.csv: empty"), std::string::npos);
  EXPECT_NE(err("Time,EyeBlinkLeft\n").find("not Timecode"), std::string::npos);
  EXPECT_NE(err("Timecode,BlendShapeCount,HeadYaw\n00:00:00:00,1,0\n").find("no ARKit blendshape column"), std::string::npos);
  EXPECT_NE(err("Timecode,BlendShapeCount,JawOpen\n").find("no rows"), std::string::npos);
  EXPECT_NE(err("Timecode,BlendShapeCount,JawOpen\n00:00:00:00,1,x\n").find("row 2, column JawOpen: 'x'"), std::string::npos);
  EXPECT_NE(err("Timecode,BlendShapeCount,JawOpen\n0:00:00,1,0\n").find("row 2: timecode"), std::string::npos);
  EXPECT_NE(err("Timecode,BlendShapeCount,JawOpen\n00:00:00:01,1,0\n00:00:00:01,1,0\n").find("row 3: timecode"),
            std::string::npos);
  EXPECT_NE(err("Timecode,BlendShapeCount,JawOpen\n00:00:00:01,1\n").find("row 2: 2 columns"), std::string::npos);
}
