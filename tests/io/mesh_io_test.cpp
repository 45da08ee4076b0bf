// Round trips through every format, and reads of real files in ../shared/data.
#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "core/files.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "io/obj.h"
#include "io/ply.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {

void expect_same_geometry(const Mesh& a, const Mesh& b, double tol) {
  ASSERT_EQ(a.V.rows(), b.V.rows());
  ASSERT_EQ(a.F.rows(), b.F.rows());
  EXPECT_LE((a.V - b.V).cwiseAbs().maxCoeff(), tol);
  EXPECT_TRUE(a.F == b.F);
}

// Texture coordinate of every triangle corner: equal however TC is laid out.
Eigen::MatrixXd corner_uv(const Mesh& m) {
  Eigen::MatrixXd C(m.F.rows() * 3, 2);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) C.row(3 * f + c) = m.TC.row(m.FTC(f, c));
  return C;
}

}  // namespace

// tinyobjloader's number parser is not correctly rounded: OBJ round trips agree to
// about 1e-15 relative, far below any scanner's precision.
TEST(MeshIo, ObjRoundTripIsExactToDoublePrecision) {
  const Mesh m = test::grid_mesh();
  const fs::path dir = test::scratch("obj_round_trip");
  const auto written = io::write_mesh(dir / "grid.obj", m);
  EXPECT_EQ(written.size(), 3u);  // obj, mtl, png
  const Mesh r = io::read_mesh(dir / "grid.obj");
  expect_same_geometry(m, r, 1e-12);
  EXPECT_TRUE(r.has_per_vertex_uv());
  EXPECT_LE((corner_uv(m) - corner_uv(r)).cwiseAbs().maxCoeff(), 1e-14);
  ASSERT_EQ(r.VC.rows(), m.VC.rows());
  EXPECT_LE((r.VC - m.VC).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_EQ(r.texture.width, 8);
  EXPECT_EQ(r.texture.pixels, m.texture.pixels);
}

TEST(MeshIo, PlyBinaryAndAsciiRoundTripsAreExact) {
  const Mesh m = test::grid_mesh();
  const fs::path dir = test::scratch("ply_round_trip");
  for (bool ascii : {false, true}) {
    io::WriteOptions o;
    o.ply_ascii = ascii;
    const fs::path p = dir / (ascii ? "ascii.ply" : "binary.ply");
    io::write_mesh(p, m, o);
    const Mesh r = io::read_mesh(p);
    expect_same_geometry(m, r, 0.0);
    EXPECT_TRUE(r.has_per_vertex_uv());
    EXPECT_EQ(corner_uv(m), corner_uv(r));
    // Colours are stored as bytes.
    EXPECT_LE((r.VC - m.VC).cwiseAbs().maxCoeff(), 0.5 / 255 + 1e-12);
    EXPECT_EQ(r.texture.pixels, m.texture.pixels) << (ascii ? "ascii" : "binary");
  }
}

TEST(MeshIo, GlbRoundTripKeepsMorphTargetsUnitsAndTexture) {
  const Mesh m = test::grid_mesh();
  const fs::path p = test::scratch("glb_round_trip") / "grid.glb";
  io::write_mesh(p, m);
  const Mesh r = io::read_mesh(p);
  EXPECT_EQ(r.units, "mm");
  expect_same_geometry(m, r, 1e-4);  // float32 in metres
  ASSERT_EQ(r.targets.size(), 1u);
  EXPECT_EQ(r.targets[0].name, "bump");
  EXPECT_LE((r.targets[0].D - m.targets[0].D).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LE((corner_uv(m) - corner_uv(r)).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(r.texture.width, 8);
  EXPECT_EQ(r.texture.pixels, m.texture.pixels);
  EXPECT_EQ(io::read_gltf_facerig_extras(p).value("units", ""), "mm");
  // The morph target applied at weight 1.
  const Mesh applied = io::read_mesh(p, {.morph_target = "bump"});
  EXPECT_NEAR(applied.V(3, 2), m.V(3, 2) + 1.5, 1e-4);
}

TEST(MeshIo, GlbWithUvSeamsMergesBackToTheSameVertices) {
  Mesh m = test::grid_mesh(4);
  // Give every triangle its own three texture coordinates: seams everywhere.
  m.TC.resize(m.F.rows() * 3, 2);
  m.FTC.resize(m.F.rows(), 3);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      m.FTC(f, c) = int(3 * f + c);
      m.TC.row(3 * f + c) << double(f % 5) / 5.0, c / 3.0;
    }
  const fs::path dir = test::scratch("glb_seams");
  io::write_mesh(dir / "seams.glb", m);
  const Mesh r = io::read_mesh(dir / "seams.glb");
  expect_same_geometry(m, r, 1e-4);
  EXPECT_LE((corner_uv(m) - corner_uv(r)).cwiseAbs().maxCoeff(), 1e-6);
  ASSERT_EQ(r.targets.size(), 1u);
  EXPECT_EQ(r.targets[0].D.rows(), m.V.rows());
  // OBJ keeps seams natively; PLY writes them as per-corner texcoord lists.
  io::write_mesh(dir / "seams.obj", m);
  io::write_mesh(dir / "seams.ply", m);
  for (const char* name : {"seams.obj", "seams.ply"}) {
    const Mesh s = io::read_mesh(dir / name);
    expect_same_geometry(m, s, 1e-12);
    EXPECT_LE((corner_uv(m) - corner_uv(s)).cwiseAbs().maxCoeff(), 1e-14) << name;
  }
}

TEST(MeshIo, QuadsAndPolygonsAreTriangulatedAndVertexOrderKept) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 5 5 5\nv 2 1 0\n"
      "f 1 2 3 4\nf 2 5 7 3\n";
  const Mesh m = io::parse_obj(obj, "quads.obj");
  EXPECT_EQ(m.V.rows(), 7);  // the unused vertex 6 is kept
  EXPECT_EQ(m.F.rows(), 4);
  EXPECT_DOUBLE_EQ(m.V(5, 0), 5.0);
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n1 1 0\n0.5 1.5 0\n0 1 0\n5 0 1 2 3 4\n";
  const Mesh p = io::parse_ply(ply, "pentagon.ply");
  EXPECT_EQ(p.F.rows(), 3);
  EXPECT_EQ(p.F(2, 2), 4);
}

TEST(MeshIo, PlyBigEndianAndExtraElementsRead) {
  std::string ply =
      "ply\nformat binary_big_endian 1.0\ncomment x\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "element face 1\nproperty list uchar int vertex_indices\nelement edge 1\nproperty int a\nproperty int b\nend_header\n";
  auto be_float = [&](float f) {
    unsigned char b[4];
    std::memcpy(b, &f, 4);
    for (int i = 3; i >= 0; --i) ply.push_back(char(b[i]));
  };
  auto be_int = [&](int v) {
    for (int i = 3; i >= 0; --i) ply.push_back(char((v >> (8 * i)) & 0xff));
  };
  const float xyz[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  for (auto& v : xyz) {
    for (float c : v) be_float(c);
    ply += std::string("\xff\x80\x00", 3);
  }
  ply.push_back(3);
  be_int(0), be_int(1), be_int(2);
  be_int(7), be_int(8);
  const Mesh m = io::parse_ply(ply, "be.ply");
  EXPECT_EQ(m.V.rows(), 3);
  EXPECT_DOUBLE_EQ(m.V(1, 0), 1.0);
  ASSERT_EQ(m.VC.rows(), 3);
  EXPECT_DOUBLE_EQ(m.VC(0, 0), 1.0);
  EXPECT_NEAR(m.VC(0, 1), 128 / 255.0, 1e-12);
}

// ---------------------------------------------------------------- real files

TEST(MeshIoShared, SimDevScanPly) {
  FACERIG_REQUIRE_SHARED("sim-dev/ict-s001");
  const Mesh m = io::read_mesh(test::shared_data() / "sim-dev/ict-s001/neutral.ply");
  EXPECT_EQ(m.V.rows(), 75318);
  EXPECT_EQ(m.F.rows(), 147304);
  EXPECT_TRUE(m.has_per_vertex_uv());
  EXPECT_EQ(m.texture.width, 640);
  EXPECT_EQ(m.texture.height, 480);
  EXPECT_GE(m.TC.minCoeff(), 0.0);
  EXPECT_LE(m.TC.maxCoeff(), 1.0);
}

TEST(MeshIoShared, FlameScanObjKeepsUnusedVertices) {
  FACERIG_REQUIRE_SHARED("scans/flame-scan");
  const Mesh m = io::read_mesh(test::shared_data() / "scans/flame-scan/scan.obj");
  EXPECT_EQ(m.V.rows(), 47653);
  EXPECT_EQ(m.F.rows(), 94445);
}

TEST(MeshIoShared, LeePerrySmithObjAndGlbAgree) {
  FACERIG_REQUIRE_SHARED("scans/lee-perry-smith");
  const fs::path dir = test::shared_data() / "scans/lee-perry-smith";
  const Mesh glb = io::read_mesh(dir / "LeePerrySmith.glb");
  EXPECT_EQ(glb.V.rows(), 9279);
  EXPECT_EQ(glb.F.rows(), 17684);
  EXPECT_TRUE(glb.has_uv());
  const Mesh obj = io::read_mesh(dir / "LeePerrySmith.obj", {.load_texture = false});
  EXPECT_EQ(obj.F.rows(), 17684);
  EXPECT_TRUE(obj.has_uv());
}

TEST(MeshIoShared, SpacetimeAsciiPly) {
  FACERIG_REQUIRE_SHARED("expressions/spacetime-faces");
  for (const char* n : {"neutral", "smile", "disgust", "surprise"}) {
    const Mesh m = io::read_mesh(test::shared_data() / "expressions/spacetime-faces" / (std::string(n) + ".ply"));
    EXPECT_EQ(m.V.rows(), 7118) << n;
    EXPECT_EQ(m.F.rows(), 14037) << n;
  }
}

TEST(MeshIoShared, IctAndMakehumanQuadsTriangulate) {
  FACERIG_REQUIRE_SHARED("ict");
  FACERIG_REQUIRE_SHARED("visemes/makehuman");
  const Mesh ict = io::read_mesh(test::shared_data() / "ict/generic_neutral_mesh.obj");
  EXPECT_EQ(ict.V.rows(), 9409);
  EXPECT_EQ(ict.F.rows(), 2 * 9230);
  EXPECT_EQ(ict.TC.rows(), 9547);
  const Mesh mh = io::read_mesh(test::shared_data() / "visemes/makehuman/neutral.obj");
  EXPECT_EQ(mh.V.rows(), 4418);
  EXPECT_EQ(mh.F.rows(), 2 * 4388);
}

TEST(MeshIoShared, SfmAnnotatedObjWithColoursAndComments) {
  // Some v lines carry "r g b # name": positions must not be disturbed by them.
  FACERIG_REQUIRE_SHARED("sfm");
  const Mesh m = io::read_mesh(test::shared_data() / "sfm/sfm_reference_annotated.obj");
  const Mesh plain = io::read_mesh(test::shared_data() / "sfm/sfm_reference.obj");
  EXPECT_EQ(m.V.rows(), 845);
  EXPECT_EQ(m.F.rows(), 1610);
  EXPECT_NEAR(m.V(11, 0), -38.0782, 1e-9);
  EXPECT_LE((m.V - plain.V).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(MeshIoShared, ReadyPlayerMeHeadMatchesReferenceObjs) {
  FACERIG_REQUIRE_SHARED("visemes/readyplayerme");
  const fs::path dir = test::shared_data() / "visemes/readyplayerme";
  EXPECT_THROW(io::read_mesh(dir / "brunette-t.glb"), Error);  // several meshes: must name one
  const Mesh head = io::read_mesh(dir / "brunette-t.glb", {.gltf_mesh = "Wolf3D_Head"});
  EXPECT_EQ(head.V.rows(), 2162);
  EXPECT_EQ(head.F.rows(), 4094);
  EXPECT_EQ(head.targets.size(), 67u);
  EXPECT_FALSE(head.texture.empty());
  for (const char* t : {"", "viseme_aa", "eyeBlinkLeft"}) {
    const std::string ref = std::string("reference_obj/Wolf3D_Head_") + (*t ? t : "neutral") + ".obj";
    const Mesh expected = io::read_mesh(dir / ref, {.load_texture = false});
    const Mesh got = io::read_mesh(dir / "brunette-t.glb", {.gltf_mesh = "Wolf3D_Head", .morph_target = t, .load_texture = false});
    ASSERT_EQ(got.V.rows(), expected.V.rows());
    EXPECT_LE((got.V - expected.V).cwiseAbs().maxCoeff(), 1e-6) << ref;
    EXPECT_TRUE(got.F == expected.F) << ref;
    EXPECT_LE((got.TC - expected.TC).cwiseAbs().maxCoeff(), 1e-6) << ref;
  }
}

TEST(MeshIoShared, MediapipeObj) {
  FACERIG_REQUIRE_SHARED("mediapipe");
  const Mesh m = io::read_mesh(test::shared_data() / "mediapipe/canonical_face_model.obj");
  EXPECT_EQ(m.V.rows(), 468);
  EXPECT_EQ(m.F.rows(), 898);
}

TEST(MeshIo, GlbBytesInMemoryNeverOpenFilesTheyName) {
  std::string json = R"({"asset":{"version":"2.0"},"buffers":[{"uri":"/etc/passwd","byteLength":12}],)"
                     R"("bufferViews":[{"buffer":0,"byteLength":12}],)"
                     R"("accessors":[{"bufferView":0,"componentType":5126,"count":1,"type":"VEC3"}],)"
                     R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}]})";
  while (json.size() % 4) json += ' ';
  std::string glb = "glTF";
  auto u32 = [&](std::uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
  u32(2);
  u32(std::uint32_t(12 + 8 + json.size()));
  u32(std::uint32_t(json.size()));
  u32(0x4E4F534A);
  glb += json;
  const std::string e = test::error_of([&] { io::parse_glb(glb, "mem.glb"); });
  EXPECT_NE(e.find("mem.glb"), std::string::npos) << e;
  // Refused before opening it (before the fix, tinygltf read it and compared its size).
  EXPECT_TRUE(e.find("not found") != std::string::npos || e.find("not read") != std::string::npos) << e;
  EXPECT_EQ(e.find("size"), std::string::npos) << e;
}
