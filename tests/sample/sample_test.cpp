// The sample subject: a synthetic face scanned like a range scanner would, in neutral and
// the six expressions, with facerig-48 landmarks and ground truth.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <mutex>
#include <sstream>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "core/files.h"
#include "core/mesh.h"
#include "geometry/mesh_query.h"
#include "io/obj.h"
#include "io/ply.h"
#include "io/subject.h"
#include "landmarks/facerig48.h"
#include "sample/face_model.h"
#include "sample/sample_face.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {

const char* const kNames[] = {"neutral", "joy", "sadness", "fear", "anger", "surprise", "disgust"};

struct Generated {
  fs::path dir;
  std::vector<fs::path> files;                // as write_sample_subject returned them
  std::vector<std::pair<int, int>> progress;  // only for a fresh generation
};

Generated generate_into(const fs::path& dir, unsigned seed) {
  Generated g;
  g.dir = dir;
  sample::SampleOptions opt;
  opt.seed = seed;
  g.files = sample::write_sample_subject(dir, opt, [&](int d, int t) { g.progress.emplace_back(d, t); });
  return g;
}

// The subject of a seed, written once for every test process of this build: CTest runs
// the tests as parallel processes, so each writes into a folder of its own and renames it
// into place (the first one wins). The folder is named after the test binary's time
// stamp, so a rebuilt generator never meets an old subject.
const Generated& generated(unsigned seed) {
  static std::mutex mutex;
  static std::map<unsigned, Generated> done;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = done.find(seed); it != done.end()) return it->second;
  const fs::path scratch_root = fs::path(FACERIG_BINARY_DIR) / "test-scratch";
  fs::create_directories(scratch_root);
  const std::string stamp =
      std::to_string(std::uint64_t(fs::last_write_time("/proc/self/exe").time_since_epoch().count()));
  const std::string prefix = "sample-s" + std::to_string(seed) + "-";
  const fs::path final_dir = scratch_root / (prefix + stamp);
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(scratch_root, ec))  // older builds' subjects
    if (const std::string n = entry.path().filename().string();
        n.rfind(prefix, 0) == 0 && n != prefix + stamp && n.find("tmp") == std::string::npos)
      fs::remove_all(entry.path(), ec);
  Generated g;
  g.dir = final_dir;
  if (!fs::exists(final_dir / "files.txt")) {
    const fs::path tmp = test::scratch(prefix + "tmp" + std::to_string(::getpid()));
    const Generated fresh = generate_into(tmp, seed);
    std::string list;
    for (const auto& f : fresh.files) list += fs::relative(f, tmp).string() + "\n";
    write_file_atomically(tmp / "files.txt", list);
    fs::rename(tmp, final_dir, ec);  // fails where another process was first: use its folder
    if (ec) fs::remove_all(tmp, ec);
  }
  std::istringstream list(read_file(final_dir / "files.txt"));
  for (std::string line; std::getline(list, line);) g.files.push_back(final_dir / line);
  return done.emplace(seed, std::move(g)).first->second;
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_file(p)); }

Eigen::Vector3d vec(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

// The ground truth of one capture: true landmarks brought back into the model frame.
struct Truth {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  std::map<std::string, Eigen::Vector3d> model;  // landmark -> position with the head motion removed
  nlohmann::json doc;
};

Truth read_truth(const fs::path& dir, const std::string& expr) {
  Truth tr;
  tr.doc = read_json(dir / "gt" / (expr + ".landmarks.gt.json"));
  const auto& rm = tr.doc["rigid_motion"];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) tr.R(r, c) = rm["rotation"][r][c].get<double>();
  tr.t = vec(rm["translation"]);
  for (auto it = tr.doc["landmarks"].begin(); it != tr.doc["landmarks"].end(); ++it)
    tr.model[it.key()] = tr.R.transpose() * (vec(it.value()) - tr.t);
  return tr;
}

// read_truth, cached: the files do not change during a run.
const Truth& truth_of(const fs::path& dir, const std::string& expr) {
  static std::mutex mutex;
  static std::map<std::string, Truth> cache;
  std::lock_guard<std::mutex> lock(mutex);
  const std::string key = (dir / expr).string();
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, read_truth(dir, expr)).first;
  return it->second;
}

// Movement of a landmark from the neutral, head motion removed.
Eigen::Vector3d moved(const fs::path& dir, const std::string& expr, const std::string& lm) {
  return truth_of(dir, expr).model.at(lm) - truth_of(dir, "neutral").model.at(lm);
}

}  // namespace

TEST(SampleSubject, WritesSubjectJsonWithTheSevenExpressions) {
  const Generated& g = generated(1);
  const nlohmann::ordered_json doc = nlohmann::ordered_json::parse(read_file(g.dir / "subject.json"));
  EXPECT_EQ(doc["name"], "sample-s1");
  EXPECT_EQ(doc["units"], "mm");
  ASSERT_EQ(doc["expressions"].size(), 7u);
  int k = 0;
  for (auto it = doc["expressions"].begin(); it != doc["expressions"].end(); ++it, ++k) {
    EXPECT_EQ(it.key(), kNames[k]);
    EXPECT_EQ(it.value()["mesh"], std::string(kNames[k]) + ".ply");
    EXPECT_EQ(it.value()["landmarks"], std::string(kNames[k]) + ".landmarks.json");
  }
  const io::Subject s = io::read_subject(g.dir);
  ASSERT_EQ(s.captures.size(), 7u);
  EXPECT_EQ(s.captures.front().name, "neutral");
  // Every file returned exists, and the expected ones are among them.
  for (const auto& f : g.files) EXPECT_TRUE(fs::is_regular_file(f)) << f;
  for (const char* n : kNames)
    for (const std::string& f : {std::string(n) + ".ply", std::string(n) + ".png", std::string(n) + ".landmarks.json",
                                "gt/" + std::string(n) + ".gt.obj", "gt/" + std::string(n) + ".landmarks.gt.json"}) {
      EXPECT_TRUE(fs::is_regular_file(g.dir / f)) << f;
      EXPECT_NE(std::find(g.files.begin(), g.files.end(), g.dir / f), g.files.end()) << f;
    }
}

TEST(SampleSubject, EveryCaptureLoadsAndItsLandmarksLieOnItsScan) {
  const Generated& g = generated(1);
  const io::Subject s = io::read_subject(g.dir);
  for (const auto& entry : s.captures) {
    SCOPED_TRACE(entry.name);
    const io::Capture c = io::load_capture(s, entry);  // refuses landmarks off the scan
    const geometry::MeshQuery scan(c.mesh.V, c.mesh.F);
    const double h = landmarks::face_size(c.landmarks);
    EXPECT_GT(h, 100);
    EXPECT_LT(h, 135);
    for (int i = 0; i < landmarks::kCount; ++i) {
      const auto p = scan.closest_point(c.landmarks.P.row(i).transpose());
      ASSERT_TRUE(p);
      EXPECT_LT(p->distance, 0.01) << landmarks::names()[i];
    }
    // Written landmarks are the true points moved onto the scan plus a little noise:
    // the true points lie on the scanned area, not over holes.
    const Truth& tr = truth_of(g.dir, entry.name);
    double noise = 0;
    for (int i = 0; i < landmarks::kCount; ++i) {
      const std::string n(landmarks::names()[i]);
      EXPECT_LT(tr.doc["snap_distance_mm"][n].get<double>(), 1.5) << n;
      noise += (c.landmarks.P.row(i).transpose() - vec(tr.doc["landmarks_snapped"][n])).norm();
    }
    EXPECT_GT(noise / landmarks::kCount, 0.1);
    EXPECT_LT(noise / landmarks::kCount, 0.8);
  }
}

TEST(SampleSubject, ScansAreTexturedRangeScans) {
  const Generated& g = generated(1);
  const nlohmann::json truth = read_json(g.dir / "gt" / "truth.json");
  const int W = truth["camera"]["width"], H = truth["camera"]["height"];
  for (const char* n : kNames) {
    SCOPED_TRACE(n);
    const Mesh m = io::read_ply(g.dir / (std::string(n) + ".ply"));
    EXPECT_GE(m.vertex_count(), 40000);
    EXPECT_LE(m.vertex_count(), 80000);
    EXPECT_GT(m.face_count(), m.vertex_count());
    EXPECT_EQ(m.texture_name, std::string(n) + ".png");
    EXPECT_NE(read_file(g.dir / (std::string(n) + ".ply")).find("comment TextureFile " + std::string(n) + ".png"),
              std::string::npos);
    ASSERT_TRUE(m.has_per_vertex_uv());
    EXPECT_GE(m.TC.minCoeff(), 0.0);
    EXPECT_LE(m.TC.maxCoeff(), 1.0);
    // The texture: the registered image, twice the scan grid, neither blank nor flat.
    ASSERT_FALSE(m.texture.empty());
    EXPECT_EQ(m.texture.width, 2 * W);
    EXPECT_EQ(m.texture.height, 2 * H);
    double sum = 0, sum2 = 0;
    for (auto b : m.texture.pixels) sum += b, sum2 += double(b) * b;
    const double count = double(m.texture.pixels.size()), mean = sum / count;
    EXPECT_GT(mean, 40);
    EXPECT_GT(std::sqrt(sum2 / count - mean * mean), 20);
    // A vertex's texel shows skin (reddish, lit), the corners of the image background.
    const auto texel = [&](double s, double t) {
      return m.texture.at(std::min(m.texture.width - 1, int(s * m.texture.width)),
                          std::min(m.texture.height - 1, int((1 - t) * m.texture.height)));
    };
    Eigen::Index front = 0;
    m.V.col(2).maxCoeff(&front);  // the nose tip region
    const std::uint8_t* skin = texel(m.TC(front, 0), m.TC(front, 1) - 0.03);
    EXPECT_GT(skin[0], skin[2]);
    EXPECT_GT(int(skin[0]), 90);
    const std::uint8_t* corner = m.texture.at(0, 0);
    EXPECT_LT(std::abs(int(corner[0]) - int(corner[2])), 30);
    // Triangles face the scanner (+z), as a scan seen from the front.
    const Eigen::MatrixXd N = vertex_normals(m.V, m.F);
    EXPECT_GT(N.col(2).mean(), 0.7);
    // Depth noise: the scan is not exactly on the true surface, but close to it.
    const Mesh gt = io::read_obj(g.dir / "gt" / (std::string(n) + ".gt.obj"), false);
    const geometry::MeshQuery truth_surface(gt.V, gt.F);
    double d2 = 0;
    int samples = 0;
    for (Eigen::Index i = 0; i < m.V.rows(); i += 97) {
      const auto p = truth_surface.closest_point(m.V.row(i).transpose());
      ASSERT_TRUE(p);
      d2 += p->distance * p->distance, ++samples;
    }
    const double rms = std::sqrt(d2 / samples);
    EXPECT_GT(rms, 0.05);
    EXPECT_LT(rms, 0.4);
  }
}

TEST(SampleSubject, TheMouthIsOpenInTheNeutralScan) {
  const Generated& g = generated(1);
  const Mesh m = io::read_ply(g.dir / "neutral.ply", false);
  const geometry::MeshQuery scan(m.V, m.F);
  const Truth& tr = truth_of(g.dir, "neutral");
  const Eigen::Vector3d up = tr.model.at("lip_upper_inner_c"), low = tr.model.at("lip_lower_inner_c");
  EXPECT_GT((up - low).norm(), 1.5);
  EXPECT_LT((up - low).norm(), 5);
  // Looking in between the inner lips from the front finds no surface: a hole ...
  const Eigen::Vector3d mid = 0.5 * (up + low);
  EXPECT_FALSE(scan.first_hit(mid + Eigen::Vector3d(0, 0, 200), -Eigen::Vector3d::UnitZ()));
  for (double dx : {-8.0, 8.0})
    EXPECT_FALSE(scan.first_hit(mid + Eigen::Vector3d(dx, 0, 200), -Eigen::Vector3d::UnitZ())) << dx;
  // ... between lips that were scanned.
  EXPECT_TRUE(scan.first_hit(up + Eigen::Vector3d(0, 2, 200), -Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(scan.first_hit(low + Eigen::Vector3d(0, -2, 200), -Eigen::Vector3d::UnitZ()));
  // The texture is dark inside the mouth.
  const nlohmann::json truth = read_json(g.dir / "gt" / "truth.json");
  const double f = truth["camera"]["focal_px"].get<double>();
  const Eigen::Vector3d C = vec(truth["camera"]["centre"]);
  const int W = truth["camera"]["width"], H = truth["camera"]["height"];
  const Image tex = read_image(g.dir / "neutral.png");
  const double px = 0.5 * W + f * (mid.x() - C.x()) / (C.z() - mid.z());
  const double py = 0.5 * H - f * (mid.y() - C.y()) / (C.z() - mid.z());
  const std::uint8_t* c = tex.at(int(2 * px), int(2 * py));
  EXPECT_LT(int(c[0]) + c[1] + c[2], 3 * 110);
}

TEST(SampleSubject, HeadMotionIsSmallAndNeutralHasNone) {
  const Generated& g = generated(1);
  const Truth& n = truth_of(g.dir, "neutral");
  EXPECT_TRUE(n.R.isIdentity(1e-12));
  EXPECT_LT(n.t.norm(), 1e-12);
  const Eigen::Vector3d centre = sample::head_centre(sample::make_identity(1));
  for (int k = 1; k < 7; ++k) {
    SCOPED_TRACE(kNames[k]);
    const Truth& tr = truth_of(g.dir, kNames[k]);
    EXPECT_TRUE((tr.R.transpose() * tr.R).isIdentity(1e-9));
    EXPECT_NEAR(tr.R.determinant(), 1, 1e-9);
    const double deg = Eigen::AngleAxisd(tr.R).angle() * 180 / 3.14159265358979323846;
    EXPECT_GT(deg, 0.5);
    EXPECT_LE(deg, 3.0 + 1e-9);
    // The head centre moves by the translation only: up to 5 mm.
    const double shift = (tr.R * centre + tr.t - centre).norm();
    EXPECT_GT(shift, 0.5);
    EXPECT_LE(shift, 5.0 + 1e-9);
  }
}

TEST(SampleExpressions, MoveTheFaceTheWayTheExpressionReads) {
  const fs::path dir = generated(1).dir;
  auto m = [&](const char* e, const char* l) { return moved(dir, e, l); };
  // Joy: mouth corners up and outwards, cheeks up.
  for (const char* c : {"mouth_corner_l", "mouth_corner_r"}) EXPECT_GT(m("joy", c).y(), 3) << c;
  EXPECT_GT(m("joy", "mouth_corner_l").x(), 1.5);
  EXPECT_LT(m("joy", "mouth_corner_r").x(), -1.5);
  EXPECT_GT(m("joy", "cheek_l").y(), 1);
  // Sadness: inner brows up, mouth corners down.
  for (const char* b : {"brow_inner_l", "brow_inner_r"}) EXPECT_GT(m("sadness", b).y(), 2) << b;
  for (const char* c : {"mouth_corner_l", "mouth_corner_r"}) EXPECT_LT(m("sadness", c).y(), -2) << c;
  // Fear: brows up and drawn together, eyes wide, jaw a little open.
  for (const char* b : {"brow_mid_l", "brow_mid_r"}) EXPECT_GT(m("fear", b).y(), 3) << b;
  EXPECT_LT(m("fear", "brow_inner_l").x(), -0.5);
  EXPECT_GT(m("fear", "brow_inner_r").x(), 0.5);
  for (const char* e : {"eye_upper_l", "eye_upper_r"}) EXPECT_GT(m("fear", e).y(), 1.5) << e;
  EXPECT_LT(m("fear", "chin").y(), -2);
  // Anger: brows down and together, lips pressed (the inner lips closer).
  for (const char* b : {"brow_inner_l", "brow_inner_r"}) EXPECT_LT(m("anger", b).y(), -2) << b;
  EXPECT_LT(m("anger", "brow_inner_l").x(), -1);
  EXPECT_GT(m("anger", "brow_inner_r").x(), 1);
  EXPECT_GT(m("anger", "lip_lower_inner_c").y() - m("anger", "lip_upper_inner_c").y(), 1.5);
  // Surprise: brows up, the jaw dropped and the mouth wide open.
  for (const char* b : {"brow_mid_l", "brow_mid_r", "brow_inner_l"}) EXPECT_GT(m("surprise", b).y(), 5) << b;
  EXPECT_LT(m("surprise", "chin").y(), -5);
  EXPECT_LT(m("surprise", "lip_lower_inner_c").y(), -8);
  EXPECT_LT(std::abs(m("surprise", "lip_upper_inner_c").y()), 2.5);
  EXPECT_GT(m("surprise", "eye_upper_l").y(), 2);
  // Disgust: upper lip raised, mouth corners down, brows lowered.
  for (const char* l : {"lip_upper_outer_l", "lip_upper_outer_r"}) EXPECT_GT(m("disgust", l).y(), 2) << l;
  for (const char* c : {"mouth_corner_l", "mouth_corner_r"}) EXPECT_LT(m("disgust", c).y(), -1) << c;
  EXPECT_LT(m("disgust", "brow_inner_l").y(), -1);
  // Everywhere: the forehead centre and temples stay nearly still (the skull does not
  // move), and no landmark moves more than a face can.
  for (int k = 1; k < 7; ++k) {
    SCOPED_TRACE(kNames[k]);
    double most = 0;
    for (int i = 0; i < landmarks::kCount; ++i)
      most = std::max(most, moved(dir, kNames[k], std::string(landmarks::names()[i])).norm());
    EXPECT_GT(most, 3);
    EXPECT_LT(most, 25);
    EXPECT_LT(moved(dir, kNames[k], "temple_l").norm(), 4);
    EXPECT_LT(moved(dir, kNames[k], "nose_tip").norm(), 2.5);
  }
}

TEST(SampleExpressions, GroundTruthMeshesShareOneTopology) {
  const fs::path dir = generated(1).dir;
  const Mesh n = io::read_obj(dir / "gt" / "neutral.gt.obj", false);
  EXPECT_GT(n.vertex_count(), 10000);
  for (int k = 1; k < 7; ++k) {
    SCOPED_TRACE(kNames[k]);
    const Mesh m = io::read_obj(dir / "gt" / (std::string(kNames[k]) + ".gt.obj"), false);
    ASSERT_EQ(m.vertex_count(), n.vertex_count());
    ASSERT_EQ(m.F, n.F);
    ASSERT_EQ(m.TC, n.TC);  // vt = the material point, the same in every expression
    // With the head motion removed the skull stays and the face moves a few mm.
    const Truth& tr = truth_of(dir, kNames[k]);
    const Eigen::MatrixXd back = ((m.V.rowwise() - tr.t.transpose()) * tr.R);
    const Eigen::VectorXd d = (back - n.V).rowwise().norm();
    EXPECT_GT(d.maxCoeff(), 3);
    EXPECT_LT(d.maxCoeff(), 25);
    Eigen::Index top = 0;
    n.V.col(1).maxCoeff(&top);
    EXPECT_LT(d[top], 0.5);
    // The true landmarks lie on the true surface, up to the gt grid's chords (1.25 mm
    // spacing: the sharp lid margins and eye corners are the worst).
    const geometry::MeshQuery surface(m.V, m.F);
    for (auto it = tr.doc["landmarks"].begin(); it != tr.doc["landmarks"].end(); ++it)
      EXPECT_LT(surface.closest_point(vec(it.value()))->distance, it.key().rfind("eye_", 0) == 0 ? 0.6 : 0.25)
          << it.key();
  }
}

TEST(SampleSubject, SameSeedGivesIdenticalBytes) {
  const Generated& a = generated(1);
  const Generated b = generate_into(test::scratch("sample-again-s1-" + std::to_string(::getpid())), 1);
  ASSERT_EQ(a.files.size(), b.files.size());
  for (std::size_t i = 0; i < a.files.size(); ++i) {
    const fs::path rel = fs::relative(a.files[i], a.dir);
    EXPECT_EQ(rel, fs::relative(b.files[i], b.dir));
    EXPECT_TRUE(read_file(a.files[i]) == read_file(b.dir / rel)) << rel;
  }
  // Progress came after each expression.
  ASSERT_EQ(b.progress.size(), 7u);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(b.progress[i], std::make_pair(i + 1, 7));
  std::error_code ec;
  fs::remove_all(b.dir, ec);
}

TEST(SampleSubject, AnotherSeedIsAnotherFace) {
  const Generated& a = generated(1);
  const Generated& b = generated(2);
  EXPECT_EQ(read_json(b.dir / "subject.json")["name"], "sample-s2");
  const Truth ta = truth_of(a.dir, "neutral"), tb = truth_of(b.dir, "neutral");
  double most = 0;
  for (const auto& [name, p] : ta.model) most = std::max(most, (p - tb.model.at(name)).norm());
  EXPECT_GT(most, 2);
  EXPECT_NE(read_file(a.dir / "neutral.png"), read_file(b.dir / "neutral.png"));
  // Still a valid subject.
  const io::Subject s = io::read_subject(b.dir);
  for (const auto& e : s.captures) EXPECT_NO_THROW(io::load_capture(s, e)) << e.name;
}

TEST(SampleFace, IdentitiesDifferBySeedAndStayInOrder) {
  const sample::Identity a = sample::make_identity(1), b = sample::make_identity(2);
  EXPECT_NE(a.eye_x, b.eye_x);
  EXPECT_NE(a.skin, b.skin);
  for (unsigned seed = 0; seed < 50; ++seed) {
    const sample::Identity id = sample::make_identity(seed);
    EXPECT_GT(id.brow_in_y, id.eye_y + id.eye_up);
    EXPECT_GT(id.nasion_y, id.tip_y);
    EXPECT_GT(id.tip_y, id.subnasale_y + 5);
    EXPECT_GT(id.subnasale_y, id.mouth_y + id.lip_up_h);
    EXPECT_GT(id.mouth_y - id.lip_low_h, id.chin_y + 15);
    EXPECT_GT(id.gap, 1.5);
  }
}

TEST(SampleFace, MaterialMeshIsCutOpenAlongTheMouthOnly) {
  const sample::Identity id = sample::make_identity(3);
  const double step = 1.0;
  const sample::MaterialMesh m = sample::material_mesh(id, step);
  ASSERT_GT(m.F.rows(), 1000);
  const Eigen::MatrixXd V = sample::evaluate(id, sample::Expression::neutral, m.UV);
  int towards_viewer = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(m.F(f, 0)), b = V.row(m.F(f, 1)), c = V.row(m.F(f, 2));
    if ((b - a).cross(c - a).z() > 0) ++towards_viewer;
    // No triangle joins the two lips.
    double lo = 1e9, hi = -1e9, ulo = 1e9, uhi = -1e9;
    for (int k = 0; k < 3; ++k) {
      lo = std::min(lo, m.UV(m.F(f, k), 1)), hi = std::max(hi, m.UV(m.F(f, k), 1));
      ulo = std::min(ulo, m.UV(m.F(f, k), 0)), uhi = std::max(uhi, m.UV(m.F(f, k), 0));
    }
    if (lo < id.mouth_y && hi > id.mouth_y) {
      EXPECT_FALSE(ulo > -id.mouth_w - 1e-9 && uhi < id.mouth_w + 1e-9) << f;
    }
  }
  EXPECT_EQ(towards_viewer, m.F.rows());
  // Each vertex is used, and all lie inside the skin.
  std::vector<int> used(m.UV.rows(), 0);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) used[m.F(f, k)] = 1;
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
}

TEST(SampleFace, Ibug68PointsAreMirrorImagesAcrossTheMidline) {
  const sample::Identity id = sample::make_identity(5);
  const auto M = sample::ibug68_material(id);
  // iBUG pairs (1-based): jaw k <-> 18 - k, brows, eyes, nose base, mouth.
  const std::vector<std::pair<int, int>> pairs = {
      {1, 17}, {3, 15}, {5, 13}, {7, 11}, {18, 27}, {20, 25}, {22, 23}, {37, 46}, {40, 43},
      {38, 45}, {42, 47}, {32, 36}, {49, 55}, {51, 53}, {59, 57}, {61, 65}, {62, 64}, {68, 66}};
  for (const auto& [a, b] : pairs) {
    EXPECT_NEAR(M(a - 1, 0), -M(b - 1, 0), 0.1) << a << " " << b;
    EXPECT_NEAR(M(a - 1, 1), M(b - 1, 1), 0.1) << a << " " << b;
    EXPECT_LT(M(a - 1, 0), 0) << a;  // the subject's right is -x
  }
  for (int n : {9, 28, 31, 34, 52, 58, 63, 67}) EXPECT_NEAR(M(n - 1, 0), 0, 1e-9) << n;
  for (int n = 1; n <= 68; ++n) EXPECT_TRUE(sample::inside_material(id, M(n - 1, 0), M(n - 1, 1))) << n;
  // Top to bottom: brows, eyes, nose tip, mouth, chin.
  EXPECT_GT(M(19, 1), M(37, 1));
  EXPECT_GT(M(37, 1), M(30, 1));
  EXPECT_GT(M(30, 1), M(62, 1));
  EXPECT_GT(M(62, 1), M(8, 1));
}
