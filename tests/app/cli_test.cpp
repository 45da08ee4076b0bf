// The CLI contract: verbs documented, bad input gets a clear error, exit != 0, and no
// output file left behind.
#include <gtest/gtest.h>

#include <fstream>

#include "io/mesh_io.h"
#include "landmarks/facerig48.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {
void write_text(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}
std::string q(const fs::path& p) {
  // Built by appending: GCC 12 warns falsely (-Wrestrict) on "'" + std::string.
  std::string s(1, '\'');
  s.append(p.string());
  s.push_back('\'');
  return s;
}
bool folder_has_only(const fs::path& dir, std::size_t n) {
  return std::size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator())) == n;
}
}  // namespace

TEST(Cli, HelpDocumentsEveryVerb) {
  const auto r = test::run_cli("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* verb :
       {"sample", "landmarks", "convert", "info", "correspond", "build", "pose", "animate", "render", "transfer",
        "average", "caricature", "speak", "model", "demo"}) {
    EXPECT_NE(r.output.find(verb), std::string::npos) << verb;
    // Every verb documents its own options.
    const auto own = test::run_cli(std::string(verb) + " --help");
    EXPECT_EQ(own.exit_code, 0) << verb;
    EXPECT_NE(own.output.find("Options:"), std::string::npos) << verb << "\n" << own.output;
  }
  const auto render = test::run_cli("render --help");
  for (const char* opt : {"--sheet", "--video", "--audio", "--view", "--size", "--weights"})
    EXPECT_NE(render.output.find(opt), std::string::npos) << opt;
  const auto lm = test::run_cli("landmarks --help");
  EXPECT_NE(lm.output.find("from-ibug68"), std::string::npos);
  EXPECT_NE(test::run_cli("no-such-verb").exit_code, 0);
}

TEST(Cli, BadMeshesGetClearErrorsAndLeaveNoOutput) {
  const fs::path dir = test::scratch("cli_bad_meshes");
  struct Case {
    const char* file;
    std::string text;
    const char* expect;
  };
  const std::string ply_head =
      "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nproperty float y\n"
      "property float z\nelement face 10\nproperty list uchar int vertex_indices\nend_header\n";
  const std::vector<Case> cases = {
      {"missing.obj", "", "no such file"},
      {"nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no faces"},
      {"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "vertex"},
      {"inf.obj", "v 1e999 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "non-finite"},
      {"truncated.ply", ply_head + std::string(40, '\0'), "truncated"},
      {"nan.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty list uchar int vertex_indices\nend_header\nnan 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
       "non-finite"},
      {"range.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
       "vertex 7"},
      {"empty.ply", "", "not a PLY"},
      {"bad.glb", "glTF\x02\0\0\0\xff\xff\0\0", "GLB"},
      {"notjson.gltf", "{ nope", "glTF"},
      {"unknown.xyz", "1 2 3\n", "unknown mesh type"},
  };
  for (const Case& c : cases) {
    const fs::path in = dir / c.file;
    if (std::string(c.file) != "missing.obj") write_text(in, c.text);
    const fs::path out = dir / "out" / (std::string(c.file) + ".glb");
    const auto r = test::run_cli("convert " + q(in) + " -o " + q(out));
    EXPECT_NE(r.exit_code, 0) << c.file;
    EXPECT_NE(r.output.find(c.file), std::string::npos) << c.file << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.file << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.file;
  }
  // Nothing half-written: the out folder holds no temporary files either.
  if (fs::exists(dir / "out")) {
    EXPECT_TRUE(folder_has_only(dir / "out", 0));
  }
}

TEST(Cli, ConvertWritesEveryFormat) {
  const fs::path dir = test::scratch("cli_convert");
  io::write_mesh(dir / "grid.ply", test::grid_mesh());
  for (const char* out : {"a.obj", "b.glb", "c.ply"}) {
    const auto r = test::run_cli("convert " + q(dir / "grid.ply") + " -o " + q(dir / "out" / out));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find(out), std::string::npos);
    const Mesh m = io::read_mesh(dir / "out" / out);
    EXPECT_EQ(m.V.rows(), 36);
  }
}

TEST(Cli, ConvertReorientsAndMovesAndRefusesMirrors) {
  const fs::path dir = test::scratch("cli_convert_axes");
  const Mesh grid = test::grid_mesh();
  io::write_mesh(dir / "grid.ply", grid);
  const auto r = test::run_cli("convert " + q(dir / "grid.ply") + " --axes=-y,-x,-z --translate=1,2,3 -o " +
                               q(dir / "turned.ply"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Mesh m = io::read_mesh(dir / "turned.ply");
  ASSERT_EQ(m.V.rows(), grid.V.rows());
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    EXPECT_DOUBLE_EQ(m.V(i, 0), -grid.V(i, 1) + 1);
    EXPECT_DOUBLE_EQ(m.V(i, 1), -grid.V(i, 0) + 2);
    EXPECT_DOUBLE_EQ(m.V(i, 2), -grid.V(i, 2) + 3);
  }
  EXPECT_EQ(m.F, grid.F);  // a rotation keeps the winding
  ASSERT_EQ(test::run_cli("convert " + q(dir / "grid.ply") + " --scale 2.5 -o " + q(dir / "big.ply")).exit_code, 0);
  EXPECT_LT((io::read_mesh(dir / "big.ply").V - 2.5 * grid.V).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NE(test::run_cli("convert " + q(dir / "grid.ply") + " --scale -1 -o " + q(dir / "bad.ply")).exit_code, 0);
  const auto mirror = test::run_cli("convert " + q(dir / "grid.ply") + " --axes=-x,y,z -o " + q(dir / "bad.ply"));
  EXPECT_NE(mirror.exit_code, 0);
  EXPECT_NE(mirror.output.find("mirrors"), std::string::npos) << mirror.output;
  const auto twice = test::run_cli("convert " + q(dir / "grid.ply") + " --axes=x,x,z -o " + q(dir / "bad.ply"));
  EXPECT_NE(twice.output.find("once"), std::string::npos) << twice.output;
  const auto nan = test::run_cli("convert " + q(dir / "grid.ply") + " --translate=1,nan,3 -o " + q(dir / "bad.ply"));
  EXPECT_NE(nan.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir / "bad.ply"));
}

TEST(Cli, BrokenLandmarkFileIsRefusedNamingThePoint) {
  const fs::path dir = test::scratch("cli_landmarks");
  landmarks::Landmarks l;
  for (int i = 0; i < 48; ++i) l.P.row(i) << i, i, i;
  auto j = landmarks::landmarks_to_json(l);
  j["landmarks"].erase("nose_tip");
  write_text(dir / "l.json", j.dump());
  const auto r = test::run_cli("landmarks check " + q(dir / "l.json"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("l.json"), std::string::npos);
  EXPECT_NE(r.output.find("nose_tip"), std::string::npos);
}

TEST(CliShared, FromIbug68NamesThePointsAFileLacks) {
  FACERIG_REQUIRE_SHARED("scans/flame-scan");
  const fs::path dir = test::shared_data() / "scans/flame-scan";
  const fs::path out = test::scratch("cli_flame") / "flame.landmarks.json";
  const auto r = test::run_cli("landmarks from-ibug68 " + q(dir / "scan.obj") + " " + q(dir / "scan_lmks_51.txt") +
                               " -o " + q(out));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("scan_lmks_51.txt"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1, 3, 5, 7, 9, 11, 13, 15, 17"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}
