// One units policy for every verb: each verb that writes a mesh, run on an OBJ in
// millimetres (without a units header, and with facerig's), writes a face of the same size.
// The caricature of a mm OBJ against an average GLB used to come out 1000 times too large.
#include <gtest/gtest.h>

#include "io/mesh_io.h"
#include "rig/rig.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {
std::string q(const fs::path& p) {
  std::string s(1, '\'');
  s.append(p.string());
  s.push_back('\'');
  return s;
}

// The extent of a mesh (its bounding box diagonal) in millimetres, from its recorded units.
double extent_mm(const Mesh& m) {
  const double to_mm = metres_per_unit(m.units.empty() ? "mm" : m.units) * 1000;
  return (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm() * to_mm;
}

double extent_mm(const fs::path& file) { return extent_mm(io::read_mesh(file, {.load_texture = false})); }

void run_ok(const std::string& args) {
  const auto r = test::run_cli(args + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << args << "\n" << r.output;
}
}  // namespace

TEST(Units, EveryVerbThatWritesAMeshKeepsAMillimetreObjItsSize) {
  const fs::path dir = test::scratch("units_policy");
  const rig::Rig& rig = test::sample_rig();
  ASSERT_EQ(rig.neutral.units, "mm");
  const double face_mm = extent_mm(rig.neutral);
  ASSERT_GT(face_mm, 100);
  ASSERT_LT(face_mm, 400);

  // Template-topology faces in mm: OBJs that do not say (as other tools write them), one that
  // says (facerig's header), and one in cm that says so.
  Mesh plain = rig.neutral;
  plain.units.clear();
  plain.texture = {};
  io::write_mesh(dir / "face.obj", plain);
  Mesh posed = plain;
  posed.V = rig::pose(rig, {{"joy", 1.0}});
  io::write_mesh(dir / "joy.obj", posed);
  Mesh said = plain;
  said.units = "mm";
  io::write_mesh(dir / "face-mm.obj", said);
  Mesh cm = plain;
  cm.V /= 10;
  cm.units = "cm";
  io::write_mesh(dir / "face-cm.obj", cm);
  EXPECT_EQ(io::read_mesh(dir / "face.obj").units, "");
  EXPECT_EQ(io::read_mesh(dir / "face-mm.obj").units, "mm");  // the header is read back
  EXPECT_EQ(io::read_mesh(dir / "face-cm.obj").units, "cm");
  rig::write_rig(dir / "base.glb", rig);

  // A raw scan in mm as an OBJ that does not say, with its landmarks.
  const fs::path subject = test::sample_subject();
  Mesh scan = io::read_mesh(subject / "neutral.ply", {.load_texture = false});
  scan.units.clear();
  io::write_mesh(dir / "scan.obj", scan);
  const fs::path lm = subject / "neutral.landmarks.json";

  auto expect_face_size = [&](const fs::path& out, const std::string& what) {
    const double e = extent_mm(out);
    EXPECT_GT(e, 0.7 * face_mm) << what << ": " << e << " mm, the face " << face_mm << " mm";
    EXPECT_LT(e, 1.4 * face_mm) << what << ": " << e << " mm, the face " << face_mm << " mm";
  };
  for (const char* in : {"face.obj", "face-mm.obj", "face-cm.obj"}) {
    const fs::path out = dir / (std::string("convert-") + in + ".glb");
    run_ok("convert " + q(dir / in) + " -o " + q(out));
    expect_face_size(out, std::string("convert ") + in);
  }
  run_ok("correspond " + q(dir / "scan.obj") + " --landmarks " + q(lm) + " -o " + q(dir / "correspond.glb"));
  expect_face_size(dir / "correspond.glb", "correspond");
  run_ok("average " + q(dir / "face.obj") + " " + q(dir / "joy.obj") + " --texture-size 16 -o " + q(dir / "average.glb"));
  expect_face_size(dir / "average.glb", "average");
  for (const char* out : {"caricature.glb", "caricature.obj"}) {
    run_ok("caricature " + q(dir / "face.obj") + " --average " + q(dir / "average.glb") + " --factor 1.5 -o " + q(dir / out));
    expect_face_size(dir / out, std::string("caricature -o ") + out);
  }
  run_ok("caricature " + q(dir / "face-cm.obj") + " --average " + q(dir / "average.glb") + " -o " + q(dir / "caricature-cm.glb"));
  expect_face_size(dir / "caricature-cm.glb", "caricature of a cm OBJ");
  run_ok("transfer " + q(dir / "base.glb") + " --to " + q(dir / "face.obj") + " --method bbox -o " + q(dir / "transfer.glb"));
  expect_face_size(dir / "transfer.glb", "transfer --to a template-topology OBJ");
  run_ok("transfer " + q(dir / "base.glb") + " --to " + q(dir / "scan.obj") + " --landmarks " + q(lm) +
         " --method bbox -o " + q(dir / "transfer-scan.glb"));
  expect_face_size(dir / "transfer-scan.glb", "transfer --to a raw scan OBJ");
  run_ok("model build " + q(dir / "face.obj") + " " + q(dir / "joy.obj") + " -o " + q(dir / "model.glb"));
  expect_face_size(dir / "model.glb", "model build");
  // --units says what a file does not: the same numbers in cm make a face ten times larger.
  run_ok("transfer " + q(dir / "base.glb") + " --to " + q(dir / "face.obj") + " --units cm --method bbox -o " +
         q(dir / "transfer-cm.glb"));
  EXPECT_NEAR(extent_mm(dir / "transfer-cm.glb") / face_mm, 10, 0.5);
}
