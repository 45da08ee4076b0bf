// facerig arkit and animate --arkit-csv: the 52 names in Apple's order on a new face, each
// shape where its name says, driven by a Live Link Face take, read by three.js by name.
#include <gtest/gtest.h>

#include <cstdlib>

#include "core/files.h"
#include "landmarks/facerig48.h"
#include "rig/arkit.h"
#include "rig/rig.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {

std::string q(const fs::path& f) { return "'" + f.string() + "'"; }

// The face region a landmark's neighbourhood belongs to.
std::string region_of(std::string_view lm) {
  if (lm.starts_with("eye_")) return "eyes";
  if (lm.starts_with("brow_") || lm.starts_with("forehead_")) return "brows";
  if (lm.starts_with("mouth_corner") || lm.starts_with("lip_")) return "mouth";
  if (lm == "chin" || lm == "mentolabial" || lm == "contour_r4" || lm == "contour_l4") return "jaw";
  if (lm.starts_with("nose_") || lm.starts_with("nostril") || lm == "subnasale") return "nose";
  if (lm.starts_with("cheek_")) return "cheeks";
  return "other";
}

// The regions an ARKit shape may move most.
std::vector<std::string> expected_regions(const std::string& name) {
  if (name.starts_with("eye")) return {"eyes"};
  if (name.starts_with("brow")) return {"brows"};
  if (name.starts_with("jaw")) return {"jaw", "mouth"};
  if (name.starts_with("mouthUpperUp")) return {"mouth", "nose"};  // the upper lip's top, under the nostril
  if (name.starts_with("mouth")) return {"mouth", "jaw"};
  if (name == "cheekPuff") return {"cheeks", "mouth"};
  if (name.starts_with("cheekSquint")) return {"cheeks", "eyes"};
  if (name.starts_with("nose")) return {"nose", "cheeks"};  // the sneer lifts the skin beside the nose most
  return {};
}

// Each of the rig's first 52 shapes: its largest displacement lies in the region its name says,
// on the subject's own side for a Left/Right shape (mouthLeft/Right and jawLeft/Right are
// directions, not sides). Returns the number checked.
int check_regions(const rig::Rig& r, const std::vector<std::string>& skip) {
  const landmarks::Landmarks lm = landmarks::template_landmarks(r.neutral.V);
  const Eigen::Vector3d x = landmarks::face_axes(lm).row(0).transpose();
  const Eigen::RowVector3d mid = lm[landmarks::index_of("nose_bridge")];
  int checked = 0;
  for (int k = 0; k < rig::kArkitCount; ++k) {
    const MorphTarget& s = r.shapes[std::size_t(k)];
    if (std::find(skip.begin(), skip.end(), s.name) != skip.end()) continue;
    Eigen::Index at = 0;
    const double biggest = s.D.rowwise().norm().maxCoeff(&at);
    EXPECT_GT(biggest, 0.5) << s.name << " barely moves";
    Eigen::Index near = 0;
    (lm.P.rowwise() - r.neutral.V.row(at)).rowwise().squaredNorm().minCoeff(&near);
    const std::string region = region_of(landmarks::names()[std::size_t(near)]);
    const auto want = expected_regions(s.name);
    EXPECT_NE(std::find(want.begin(), want.end(), region), want.end())
        << s.name << " moves " << region << " most (near " << landmarks::names()[std::size_t(near)] << ")";
    const bool direction = s.name.starts_with("mouthLeft") || s.name.starts_with("mouthRight") ||
                           s.name.starts_with("jawLeft") || s.name.starts_with("jawRight");
    const double side = (r.neutral.V.row(at) - mid).dot(x.transpose());
    if (!direction && s.name.ends_with("Left")) EXPECT_GT(side, 0) << s.name << " moves the right side";
    if (!direction && s.name.ends_with("Right")) EXPECT_LT(side, 0) << s.name << " moves the left side";
    ++checked;
  }
  return checked;
}

// A source in ICT-FaceKit's names: each shape a 3 mm bump (8 mm wide) at the landmark of the
// region its name says, on its side; browInnerUp and cheekPuff in halves, no tongueOut.
rig::Rig synthetic_source() {
  rig::Rig src;
  src.neutral = test::sample_rig().neutral;
  const Eigen::MatrixXd& V = src.neutral.V;
  auto bump = [&](const std::string& name, const char* landmark) {
    const Eigen::RowVector3d c = V.row(landmarks::index_of(landmark));
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(V.rows(), 3);
    for (Eigen::Index i = 0; i < V.rows(); ++i) D(i, 1) = 3.0 * std::exp(-(V.row(i) - c).squaredNorm() / (2 * 64.0));
    src.shapes.push_back({name, D});
  };
  for (const std::string_view n : rig::arkit_names()) {
    const std::string name(n);
    const bool left = name.ends_with("Left"), right = name.ends_with("Right");
    const std::string stem = left ? name.substr(0, name.size() - 4) : right ? name.substr(0, name.size() - 5) : name;
    const std::string s = left ? "l" : "r";
    if (name == "tongueOut") continue;
    if (name == "browInnerUp") {
      bump("browInnerUp_L", "brow_inner_l"), bump("browInnerUp_R", "brow_inner_r");
      continue;
    }
    if (name == "cheekPuff") {
      bump("cheekPuff_L", "cheek_l"), bump("cheekPuff_R", "cheek_r");
      continue;
    }
    const std::string ict = (left || right) && !name.starts_with("mouthLeft") && !name.starts_with("mouthRight") &&
                                    !name.starts_with("jawLeft") && !name.starts_with("jawRight")
                                ? stem + (left ? "_L" : "_R")
                                : name;
    std::string at = name.starts_with("eye")     ? "eye_upper_" + s
                     : name.starts_with("brow")  ? "brow_mid_" + s
                     : name.starts_with("jaw")   ? std::string("mentolabial")
                     : name.starts_with("cheek") ? "cheek_" + s
                     : name.starts_with("nose")  ? "nostril_" + s
                     : (left || right) && ict != name ? "mouth_corner_" + s
                                                      : std::string("lip_upper_inner_c");
    bump(ict, at.c_str());
  }
  return src;
}

}  // namespace

TEST(ArkitCli, FiftyTwoShapesInApplesOrderWhereTheirNamesSayAndATakeDrivesThem) {
  const fs::path dir = test::scratch("arkit_cli");
  rig::write_rig(dir / "source.glb", synthetic_source());
  const fs::path subject = test::sample_subject(2);  // another face than the source's
  auto r = test::run_cli("arkit " + q(subject / "neutral.ply") + " --landmarks " + q(subject / "neutral.landmarks.json") +
                         " --source " + q(dir / "source.glb") + " -o " + q(dir / "arkit.glb") + " --report " +
                         q(dir / "r.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tongueOut: the source has no such shape"), std::string::npos) << r.output;
  const rig::Rig out = rig::read_rig(dir / "arkit.glb");
  ASSERT_EQ(out.shapes.size(), 53u);  // the 52 and eyes_closed
  for (int k = 0; k < rig::kArkitCount; ++k) EXPECT_EQ(out.shapes[std::size_t(k)].name, rig::arkit_names()[std::size_t(k)]);
  EXPECT_EQ(out.shapes.back().name, "eyes_closed");
  EXPECT_EQ(out.find("tongueOut")->D.norm(), 0);
  EXPECT_EQ(check_regions(out, {"tongueOut"}), 51);
  const auto rep = nlohmann::json::parse(read_file(dir / "r.json"));
  EXPECT_EQ(rep["arkit"]["missing"], nlohmann::json::array({"tongueOut"}));
  EXPECT_EQ(rep["arkit"]["from"]["browInnerUp"], "browInnerUp_L+browInnerUp_R");

  // A take (tests/data/arkit-take.csv, from tools/arkit_take.py): 2 s at 60 fps.
  const fs::path take = fs::path(FACERIG_SOURCE_DIR) / "tests/data/arkit-take.csv";
  r = test::run_cli("animate " + q(dir / "arkit.glb") + " --arkit-csv " + q(take) + " -o " + q(dir / "take.glb"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const rig::RigFile f = rig::read_rig_file(dir / "take.glb");
  ASSERT_TRUE(f.animation.has_value());
  EXPECT_NEAR(f.animation->times.back(), 2.0, 1e-6);
  // A rig without the names the take drives is refused, naming the shape.
  rig::write_rig(dir / "plain.glb", test::sample_rig());
  r = test::run_cli("animate " + q(dir / "plain.glb") + " --arkit-csv " + q(take) + " -o " + q(dir / "x.glb"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("eyeBlinkLeft"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.glb"));
  // A source without ARKit's shapes, and no source at all, say how to make one.
  r = test::run_cli("arkit " + q(dir / "plain.glb") + " --source " + q(dir / "plain.glb") + " -o " + q(dir / "x.glb"));
  EXPECT_NE(r.output.find("has none of ARKit's 52 shapes"), std::string::npos) << r.output;
  r = test::run_cli("arkit " + q(dir / "plain.glb") + " -o " + q(dir / "x.glb"));
  EXPECT_NE(r.output.find("model import --ict"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.glb"));

  // three.js finds every shape by its ARKit name (morphTargetDictionary, as its face-capture
  // example drives a face) and the take's clip.
  const fs::path js = fs::path(FACERIG_SOURCE_DIR) / "tools/js";
  if (!fs::exists(js / "node_modules/three") || std::system("node --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "skipped (three.js part): node or tools/js/node_modules/three missing (run tools/setup.sh)";
  r = test::run_cli_command("node " + q(js / "inspect-gltf-three.mjs") + " " + q(dir / "take.glb") + " " + q(dir / "three.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto three = nlohmann::json::parse(read_file(dir / "three.json")).begin().value();
  std::vector<std::string> names(rig::arkit_names().begin(), rig::arkit_names().end());
  names.push_back("eyes_closed");
  EXPECT_EQ(three["targets"].get<std::vector<std::string>>(), names);
  const auto& jaw = three["shape_keys"]["jawOpen"];
  const auto& basis = three["shape_keys"]["Basis"];
  const MorphTarget& mine = *out.find("jawOpen");
  double worst = 0;
  for (Eigen::Index i = 0; i < mine.D.rows(); ++i)
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(jaw[std::size_t(3 * i + c)].get<double>() - basis[std::size_t(3 * i + c)].get<double>() -
                                       mine.D(i, c) * 1e-3));
  EXPECT_LT(worst, 1e-6);
  ASSERT_EQ(three["animations"].size(), 1u);
  EXPECT_NEAR(three["animations"][0]["duration"].get<double>(), 2.0, 1e-6);
}

TEST(ArkitCli, IctFaceKitsShapesOnANewFaceMoveTheRegionsTheirNamesSay) {
  FACERIG_REQUIRE_SHARED("ict/expressions");
  const fs::path shared = test::shared_data();
  const fs::path dir = test::scratch("arkit_ict");
  auto r = test::run_cli("model import --ict " + q(shared / "ict") + " --expressions " + q(shared / "ict" / "expressions") +
                         " --max-modes 5 --quiet -o " + q(dir / "ict.glb"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path subject = test::sample_subject();
  r = test::run_cli("arkit " + q(subject / "neutral.ply") + " --landmarks " + q(subject / "neutral.landmarks.json") +
                    " --source " + q(dir / "ict.glb") + " -o " + q(dir / "arkit.glb") + " --report " + q(dir / "r.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const rig::Rig out = rig::read_rig(dir / "arkit.glb");
  ASSERT_GE(out.shapes.size(), 52u);
  for (int k = 0; k < rig::kArkitCount; ++k) EXPECT_EQ(out.shapes[std::size_t(k)].name, rig::arkit_names()[std::size_t(k)]);
  // ICT-FaceKit has no tongue: tongueOut is the one shape missing.
  const auto rep = nlohmann::json::parse(read_file(dir / "r.json"));
  EXPECT_EQ(rep["arkit"]["missing"], nlohmann::json::array({"tongueOut"}));
  EXPECT_EQ(check_regions(out, {"tongueOut"}), 51);
}

TEST(ArkitCli, BlenderImportsTheFiftyTwoShapeKeysByName) {
  if (std::system("blender --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "skipped: blender not installed (tools/setup.sh installs it)";
  const fs::path dir = test::scratch("arkit_blender");
  rig::write_rig(dir / "source.glb", synthetic_source());
  const fs::path subject = test::sample_subject();
  auto r = test::run_cli("arkit " + q(subject / "neutral.ply") + " --landmarks " + q(subject / "neutral.landmarks.json") +
                         " --source " + q(dir / "source.glb") + " -o " + q(dir / "arkit.glb"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run_cli_command("blender -b --factory-startup --python " +
                            q(fs::path(FACERIG_SOURCE_DIR) / "tools/blender/inspect_gltf.py") + " -- " + q(dir / "arkit.glb") +
                            " " + q(dir / "keys.json"));
  ASSERT_TRUE(fs::exists(dir / "keys.json")) << r.output.substr(r.output.size() > 3000 ? r.output.size() - 3000 : 0);
  const auto j = nlohmann::json::parse(read_file(dir / "keys.json"));
  ASSERT_EQ(j.size(), 1u);
  const auto& keys = j.begin().value()["shape_keys"];
  for (const std::string_view n : rig::arkit_names()) EXPECT_TRUE(keys.contains(std::string(n))) << n;
  EXPECT_TRUE(keys.contains("eyes_closed"));
  EXPECT_EQ(keys.size(), 54u);  // Basis, the 52, eyes_closed
}
