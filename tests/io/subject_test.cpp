// Subject folders: reading, and errors that name the file and the entry.
#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "geometry/mesh_query.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "io/subject.h"
#include "landmarks/facerig48.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;
using facerig::test::error_of;

namespace {

// A subject of two captures of the grid mesh, with landmarks on its surface.
fs::path make_subject(const std::string& name, const std::string& subject_json = "") {
  const fs::path dir = test::scratch(name);
  Mesh m = test::grid_mesh(12);
  io::write_mesh(dir / "neutral.ply", m);
  io::write_mesh(dir / "both.glb", m);  // has the "bump" morph target
  const geometry::MeshQuery q(m.V, m.F);
  landmarks::Landmarks l;
  for (int i = 0; i < 48; ++i)
    l.P.row(i) = q.closest_point(Eigen::Vector3d(5 + (i % 8) * 12, 5 + (i / 8) * 15, 40))->point.transpose();
  landmarks::write_landmarks(dir / "neutral.landmarks.json", l);
  std::ofstream(dir / "subject.json")
      << (subject_json.empty() ? R"({"name": "grid", "units": "mm", "expressions": {
            "joy": {"mesh": "both.glb", "morph_target": "bump", "landmark_vertices": VERTS},
            "neutral": {"mesh": "neutral.ply", "landmarks": "neutral.landmarks.json"}}})"
                               : subject_json);
  return dir;
}

std::string vertex_map() {
  nlohmann::json j;
  for (int i = 0; i < 48; ++i) j[std::string(landmarks::names()[i])] = i + 10;
  return j.dump();
}


void set_json(const fs::path& dir, std::string text) {
  const auto at = text.find("VERTS");
  if (at != std::string::npos) text.replace(at, 5, vertex_map());
  std::ofstream(dir / "subject.json") << text;
}

const char* kGood = R"({"name": "grid", "units": "mm", "expressions": {
    "joy": {"mesh": "both.glb", "morph_target": "bump", "landmark_vertices": VERTS},
    "neutral": {"mesh": "neutral.ply", "landmarks": "neutral.landmarks.json"}}})";

}  // namespace

TEST(Subject, ReadsNeutralFirstAndLoadsEveryCapture) {
  const fs::path dir = make_subject("subject_good");
  set_json(dir, kGood);
  const io::Subject s = io::read_subject(dir);
  EXPECT_EQ(s.name, "grid");
  ASSERT_EQ(s.captures.size(), 2u);
  EXPECT_EQ(s.captures[0].name, "neutral");
  const io::Capture n = io::load_capture(s, s.captures[0]);
  EXPECT_EQ(n.mesh.V.rows(), 144);
  EXPECT_FALSE(n.mesh.texture.empty());
  const io::Capture j = io::load_capture(s, s.captures[1]);
  // The GLB is stored in metres and read back in mm; the morph target is applied.
  EXPECT_NEAR(j.mesh.V(20, 2), n.mesh.V(20, 2) + 1.5, 1e-4);
  EXPECT_NEAR(j.landmarks.P(0, 2), j.mesh.V(10, 2), 1e-12);
}

TEST(Subject, ErrorsNameTheFileAndTheEntry) {
  const fs::path dir = make_subject("subject_bad");
  auto err = [&](const std::string& json) {
    set_json(dir, json);
    return error_of([&] {
      const io::Subject s = io::read_subject(dir);
      for (const auto& c : s.captures) io::load_capture(s, c);
    });
  };
  const std::string file = (dir / "subject.json").string();
  std::string e = err(R"({"units": "mm", "expressions": {"joy": {"mesh": "neutral.ply", "landmarks": "neutral.landmarks.json"}}})");
  EXPECT_NE(e.find(file), std::string::npos);
  EXPECT_NE(e.find("no \"neutral\""), std::string::npos) << e;
  e = err(R"({"units": "mm", "expressions": {"neutral": {"mesh": "gone.ply", "landmarks": "neutral.landmarks.json"}}})");
  EXPECT_NE(e.find("expression 'neutral'"), std::string::npos) << e;
  EXPECT_NE(e.find("gone.ply"), std::string::npos) << e;
  e = err(R"({"units": "inch", "expressions": {"neutral": {"mesh": "neutral.ply", "landmarks": "neutral.landmarks.json"}}})");
  EXPECT_NE(e.find("units"), std::string::npos) << e;
  e = err(R"({"units": "mm", "expressions": {"neutral": {"mesh": "neutral.ply"}}})");
  EXPECT_NE(e.find("neither"), std::string::npos) << e;
  e = err(R"({"units": "mm", "expressions": {"neutral": {"mesh": "neutral.ply", "landmarks": "neutral.landmarks.json"},
            "joy": {"mesh": "both.glb", "morph_target": "frown", "landmark_vertices": VERTS}}})");
  EXPECT_NE(e.find("frown"), std::string::npos) << e;
  EXPECT_NE(e.find("expression 'joy'"), std::string::npos) << e;
  e = err("{\"units\": \"mm\", \"expressions\": ");
  EXPECT_NE(e.find("not valid JSON"), std::string::npos) << e;
  // Landmarks off the mesh (here: the right file, the wrong units).
  landmarks::Landmarks l = landmarks::read_landmarks(dir / "neutral.landmarks.json");
  l.P *= 10.0;
  landmarks::write_landmarks(dir / "neutral.landmarks.json", l);
  e = err(kGood);
  EXPECT_NE(e.find("neutral.landmarks.json"), std::string::npos) << e;
  EXPECT_NE(e.find("from the mesh surface"), std::string::npos) << e;
}

TEST(SubjectShared, SimDevSubjectLoads) {
  FACERIG_REQUIRE_SHARED("sim-dev/ict-s001");
  const io::Subject s = io::read_subject(test::shared_data() / "sim-dev/ict-s001");
  EXPECT_EQ(s.captures.size(), 7u);
  EXPECT_EQ(s.units, "mm");
  const io::Capture c = io::load_capture(s, *s.find("surprise"));
  EXPECT_GT(c.mesh.V.rows(), 40000);
  EXPECT_GT(landmarks::face_size(c.landmarks), 90.0);
}
