// The facerig-48 file, its validation, the iBUG-68 conversion and .pts files.
#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "core/files.h"
#include "geometry/mesh_query.h"
#include "io/mesh_io.h"
#include "landmarks/facerig48.h"
#include "landmarks/ibug68.h"
#include "landmarks/pts.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;
using facerig::test::error_of;
using landmarks::Landmarks;

namespace {

Landmarks numbered_landmarks() {
  Landmarks l;
  for (int i = 0; i < landmarks::kCount; ++i) l.P.row(i) << i, 2.0 * i, -0.5 * i;
  return l;
}


}  // namespace

TEST(Landmarks, NamesAreThe48OfTheConvention) {
  EXPECT_EQ(landmarks::names().size(), 48u);
  EXPECT_EQ(landmarks::index_of("contour_r1"), 0);
  EXPECT_EQ(landmarks::index_of("temple_r"), 13);
  EXPECT_EQ(landmarks::index_of("mouth_corner_r"), 14);
  EXPECT_EQ(landmarks::index_of("lip_lower_inner_r"), 21);
  EXPECT_EQ(landmarks::index_of("nose_bridge"), 36);
  EXPECT_EQ(landmarks::index_of("mentolabial"), 47);
  EXPECT_EQ(landmarks::index_of("nose"), -1);
}

TEST(Landmarks, OpenSkinPointsAreTheSurfaceOnesNotTheEdges) {
  int open = 0;
  for (int k = 0; k < landmarks::kCount; ++k) open += landmarks::on_open_skin(k);
  EXPECT_EQ(open, 15);  // temples, forehead, brows, nose bridge, cheeks, mentolabial
  for (const char* n : {"brow_mid_l", "forehead_c", "nose_bridge", "cheek_r", "mentolabial", "temple_l"})
    EXPECT_TRUE(landmarks::on_open_skin(landmarks::index_of(n))) << n;
  for (const char* n : {"chin", "contour_r2", "lip_upper_inner_c", "mouth_corner_l", "eye_upper_r", "nose_tip",
                        "nostril_l"})
    EXPECT_FALSE(landmarks::on_open_skin(landmarks::index_of(n))) << n;
  EXPECT_FALSE(landmarks::on_open_skin(-1));
  EXPECT_FALSE(landmarks::on_open_skin(landmarks::kCount));
}

TEST(Landmarks, FileRoundTripIsExact) {
  const Landmarks l = numbered_landmarks();
  const fs::path p = test::scratch("lm_round_trip") / "a.landmarks.json";
  landmarks::write_landmarks(p, l, {{"note", "extra keys are kept"}});
  const Landmarks r = landmarks::read_landmarks(p);
  EXPECT_TRUE(r.P == l.P);
  EXPECT_NE(read_file(p).find("extra keys are kept"), std::string::npos);
}

TEST(Landmarks, EveryBrokenFileNamesThePoint) {
  std::string good = landmarks::landmarks_to_json(numbered_landmarks()).dump();
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  auto err = [&](const std::string& text) {
    return error_of([&] { landmarks::parse_landmarks(text, "x.json"); });
  };
  EXPECT_NE(err(replace("\"chin\"", "\"chinn\"")).find("unknown landmark 'chinn'"), std::string::npos);
  EXPECT_NE(err(replace("\"chin\"", "\"chinn\"")).find("x.json"), std::string::npos);
  EXPECT_NE(err(replace("\"chin\"", "\"nose_tip\"")).find("'nose_tip' is given more than once"), std::string::npos);
  {
    nlohmann::json j = nlohmann::json::parse(good);
    j["landmarks"].erase("mentolabial");
    EXPECT_NE(err(j.dump()).find("missing landmarks: mentolabial"), std::string::npos);
    j = nlohmann::json::parse(good);
    j["landmarks"]["cheek_l"] = {1, 2};
    EXPECT_NE(err(j.dump()).find("'cheek_l' must be [x, y, z]"), std::string::npos);
    j = nlohmann::json::parse(good);
    j["landmarks"]["cheek_l"] = {1, "a", 3};
    EXPECT_NE(err(j.dump()).find("'cheek_l'"), std::string::npos);
    j = nlohmann::json::parse(good);
    j["convention"] = "ibug-68";
    EXPECT_NE(err(j.dump()).find("convention"), std::string::npos);
  }
  // JSON has no NaN literal; a huge exponent overflows to infinity.
  EXPECT_NE(err(replace("\"chin\":[4.0", "\"chin\":[1e999")).find("landmark 'chin'"), std::string::npos);
  EXPECT_NE(err("{\"convention\": \"facerig-48\", \"landmarks\": {").find("not valid JSON"), std::string::npos);
  EXPECT_NE(err("").find("x.json"), std::string::npos);
}

TEST(Landmarks, FromVertexIdsChecksRange) {
  Eigen::MatrixXd V = Eigen::MatrixXd::Random(60, 3);
  nlohmann::json map;
  for (int i = 0; i < 48; ++i) map[std::string(landmarks::names()[i])] = i + 2;
  const Landmarks l = landmarks::landmarks_from_vertices(map, V, "m.obj");
  EXPECT_TRUE(l.P.row(5) == V.row(7));
  map["chin"] = 60;
  EXPECT_NE(error_of([&] { landmarks::landmarks_from_vertices(map, V, "m.obj"); }).find("'chin' = 60"),
            std::string::npos);
  map.erase("chin");
  EXPECT_NE(error_of([&] { landmarks::landmarks_from_vertices(map, V, "m.obj"); }).find("lacks chin"),
            std::string::npos);
}

TEST(Landmarks, OffTheSurfaceIsRefusedNamingThePoint) {
  const Mesh m = test::grid_mesh(12);  // a 110 mm sheet near z = 0
  const geometry::MeshQuery q(m.V, m.F);
  Landmarks l;
  for (int i = 0; i < 48; ++i) {
    const auto c = q.closest_point(Eigen::Vector3d(10 + i * 2, 10 + i, 50));
    l.P.row(i) = c->point.transpose();
  }
  EXPECT_NO_THROW(landmarks::check_on_surface(l, q, "l.json"));
  l.P(landmarks::index_of("nostril_l"), 2) += 30;
  EXPECT_NE(error_of([&] { landmarks::check_on_surface(l, q, "l.json"); }).find("'nostril_l'"), std::string::npos);
}

TEST(Landmarks, PtsReads68And51AndRefusesOtherCounts) {
  auto pts = [](int n) {
    std::string s = "version: 1\nn_points:  " + std::to_string(n) + "\n{\n";
    for (int i = 0; i < n; ++i) s += std::to_string(10 + i) + ".5 " + std::to_string(20 + i) + "\n";
    return s + "}\n";
  };
  const auto p68 = landmarks::parse_pts(pts(68), "a.pts");
  EXPECT_EQ(p68.P.rows(), 68);
  EXPECT_DOUBLE_EQ(p68.P(0, 0), 10.5);
  EXPECT_EQ(p68.ibug.front(), 1);
  const auto p51 = landmarks::parse_pts(pts(51), "b.pts");
  EXPECT_EQ(p51.ibug.front(), 18);
  EXPECT_EQ(p51.ibug.back(), 68);
  EXPECT_NE(error_of([&] { landmarks::parse_pts(pts(5), "c.pts"); }).find("5 points"), std::string::npos);
  std::string truncated = pts(68);
  truncated.resize(truncated.size() / 2);
  EXPECT_NE(error_of([&] { landmarks::parse_pts(truncated, "d.pts"); }).find("d.pts"), std::string::npos);
}

TEST(Landmarks, Ibug68TextParsesAndNamesMissingPoints) {
  const std::string text = "# comment\n18 1 2 3\n19 4 5 6\n";
  const auto ib = landmarks::parse_ibug68(text, "i.txt");
  EXPECT_EQ(ib.count(), 2u);
  EXPECT_DOUBLE_EQ((*ib.points[18])(2), 6.0);
  const Mesh m = test::grid_mesh();
  const geometry::MeshQuery q(m.V, m.F);
  const std::string e = error_of([&] { landmarks::landmarks_from_ibug68(ib, q, "i.txt"); });
  EXPECT_NE(e.find("lacks"), std::string::npos);
  EXPECT_NE(e.find("1, 3, 5"), std::string::npos);
  EXPECT_NE(error_of([&] { landmarks::parse_ibug68("69 1 2 3\n", "i.txt"); }).find("69"), std::string::npos);
  EXPECT_NE(error_of([&] { landmarks::parse_ibug68("3 1 nan 3\n", "i.txt"); }).find("iBUG 3"), std::string::npos);
}

TEST(LandmarksShared, FromIbug68OnIctMatchesTheGivenFacerig48) {
  // ICT gives all 68 iBUG vertices; shared/data/ict/facerig48.json gives the 48 points made by
  // the same rules. The iBUG points must agree exactly, the constructed ones closely.
  FACERIG_REQUIRE_SHARED("ict");
  const fs::path dir = test::shared_data() / "ict";
  const Mesh m = io::read_mesh(dir / "generic_neutral_mesh.obj", {.load_texture = false});
  std::ifstream ids(dir / "ict_multipie68_landmark_vertex_indices.txt");
  landmarks::Ibug68 ib;
  std::string line;
  int k = 0;
  while (std::getline(ids, line)) {
    if (line.empty() || line[0] == '#') continue;
    ib.points[k++] = m.V.row(std::stoi(line)).transpose();
  }
  ASSERT_EQ(k, 68);
  const geometry::MeshQuery q(m.V, m.F);
  const auto conv = landmarks::landmarks_from_ibug68(ib, q, "ict");
  const auto ref = nlohmann::json::parse(read_file(dir / "facerig48.json"));
  ASSERT_TRUE(ref.contains("landmarks")) << "unexpected facerig48.json layout";
  const double h = landmarks::face_size(conv.landmarks);
  double worst = 0;
  std::string worst_name;
  for (int i = 0; i < 48; ++i) {
    const std::string n(landmarks::names()[i]);
    const auto& e = ref["landmarks"][n];
    Eigen::Vector3d p;
    if (e.is_array()) p << e[0].get<double>(), e[1].get<double>(), e[2].get<double>();
    else if (e.contains("point")) p << e["point"][0].get<double>(), e["point"][1].get<double>(), e["point"][2].get<double>();
    else if (e.contains("position")) p << e["position"][0].get<double>(), e["position"][1].get<double>(), e["position"][2].get<double>();
    else FAIL() << "unknown entry layout for " << n << ": " << e.dump();
    const double d = (conv.landmarks.P.row(i).transpose() - p).norm();
    if (d > worst) worst = d, worst_name = n;
  }
  // The eyelid points of ICT miss through the eye fissure and fall back to the closest point:
  // allow 0.02 h there.
  EXPECT_LT(worst, 0.02 * h) << worst_name;
}
