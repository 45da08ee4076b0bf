// Reconstruction from one photo: a face made from known coefficients and pose, its landmarks
// projected, is recovered; the texture takes the photo's colours; bad input is refused.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <random>

#include "core/files.h"
#include "io/mesh_io.h"
#include "landmarks/ibug68.h"
#include "reconstruct/model.h"
#include "reconstruct/reconstruct.h"
#include "rig/rig.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;
using facerig::test::error_of;

namespace {

// A model of the sample people: their principal components and the first person's six
// expressions as further modes (so landmarks move a lot with the coefficients).
const reconstruct::FaceModel& sample_model() {
  static const reconstruct::FaceModel m = [] {
    std::vector<Mesh> faces;
    for (unsigned seed : {1u, 2u, 3u}) faces.push_back(test::sample_rig(seed).neutral);
    reconstruct::FaceModel model = reconstruct::model_from_faces(faces, {"s1", "s2", "s3"});
    for (const auto& s : test::sample_rig(1).shapes) model.modes.push_back({"mode_" + s.name, s.D});
    model.mean.texture = {};
    return model;
  }();
  return m;
}

Eigen::Matrix3d rotation(double yaw, double pitch, double roll) {
  const double d = M_PI / 180;
  return (Eigen::AngleAxisd(yaw * d, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(pitch * d, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(roll * d, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

// The sample model's face with its first coefficients set (the rest 0), in N(0, 1) units.
Eigen::MatrixXd face_of(const reconstruct::FaceModel& m, std::initializer_list<double> first) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(Eigen::Index(m.modes.size()));
  Eigen::Index j = 0;
  for (double v : first) c[j++] = v;
  return reconstruct::model_shape(m, c);
}

// The model's iBUG points of face V seen by camera c, as a .pts file gives them (1-based).
landmarks::Points2D project_points(const reconstruct::FaceModel& m, const Eigen::MatrixXd& V, const reconstruct::Camera& c,
                                   bool jaw) {
  const auto layout = reconstruct::completed(m.ibug68);
  landmarks::Points2D p;
  for (int k = jaw ? 1 : 18; k <= 68; ++k) {
    const Eigen::Vector2d uv = c.project(layout[std::size_t(k - 1)]->on(V, m.mean.F).transpose());
    p.ibug.push_back(k);
    p.P.conservativeResize(p.P.rows() + 1, 2);
    p.P.row(p.P.rows() - 1) << uv.x() + 0.5, uv.y() + 0.5;
  }
  return p;
}

// A scaled-orthographic camera at 2.5 px/mm, centred on a 640 by 640 image, the face turned by `yaw`.
reconstruct::Camera turned_camera(double yaw) {
  reconstruct::Camera c;
  c.R = rotation(yaw, 0, 0);
  c.scale = 2.5;
  c.cx = c.cy = 320;
  return c;
}

double rms_distance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return std::sqrt((A - B).rowwise().squaredNorm().mean());
}

// Distance after removing the best similarity (the fit cannot know the face's size from a
// scaled-orthographic view: a bigger face farther away looks the same).
double rms_after_similarity(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const Eigen::RowVector3d ca = A.colwise().mean(), cb = B.colwise().mean();
  const Eigen::MatrixXd a = A.rowwise() - ca, b = B.rowwise() - cb;
  const double s = (a.array() * b.array()).sum() / a.squaredNorm();
  return rms_distance(s * a, b);
}

// The sample people's principal components with the first person's six shapes as the model's
// expressions (blendshapes at weight 1), as imported models hold them.
const reconstruct::FaceModel& expression_model() {
  static const reconstruct::FaceModel m = [] {
    std::vector<Mesh> faces;
    for (unsigned seed : {1u, 2u, 3u}) faces.push_back(test::sample_rig(seed).neutral);
    reconstruct::FaceModel model = reconstruct::model_from_faces(faces, {"s1", "s2", "s3"});
    for (const auto& s : test::sample_rig(1).shapes) model.expressions.push_back({s.name, s.D});
    model.mean.texture = {};
    return model;
  }();
  return m;
}

int expression_index(const reconstruct::FaceModel& m, const std::string& name) {
  for (std::size_t e = 0; e < m.expressions.size(); ++e)
    if (m.expressions[e].name == name) return int(e);
  ADD_FAILURE() << "no expression " << name;
  return 0;
}

}  // namespace

TEST(Reconstruct, NormRegionIsTheChiDistributionsPercentile) {
  // chi-square 99th percentiles: 20.090 (8 degrees of freedom), 76.154 (50), 92.010 (63).
  EXPECT_NEAR(reconstruct::coefficient_norm_p99(8), std::sqrt(20.090), 0.01);
  EXPECT_NEAR(reconstruct::coefficient_norm_p99(50), std::sqrt(76.154), 0.005);
  EXPECT_NEAR(reconstruct::coefficient_norm_p99(63), std::sqrt(92.010), 0.005);
}

TEST(Reconstruct, ASmileIsFittedAsASmileAndNeutralRemovesIt) {
  const auto& m = expression_model();
  const int joy = expression_index(m, "joy");
  Eigen::VectorXd id(Eigen::Index(m.modes.size()));
  id << 0.9, -0.6;
  const Eigen::MatrixXd neutral = reconstruct::model_shape(m, id);
  const Eigen::MatrixXd smiling = neutral + 0.8 * m.expressions[std::size_t(joy)].D;
  reconstruct::Camera c;
  c.R = rotation(15, 4, 2);
  c.t << 10, -6, 0;
  c.scale = 2.5;
  c.cx = c.cy = 320;
  const auto pts = project_points(m, smiling, c, /*jaw=*/false);
  reconstruct::FitOptions o;
  const auto r = reconstruct::fit_to_landmarks(m, pts, 640, 640, o, "synthetic");
  ASSERT_EQ(r.expression_weights.size(), Eigen::Index(m.expressions.size()));
  EXPECT_EQ(r.expression_names[std::size_t(joy)], "joy");
  EXPECT_NEAR(r.expression_weights[joy], 0.8, 0.2);
  for (Eigen::Index e = 0; e < r.expression_weights.size(); ++e) {
    EXPECT_GE(r.expression_weights[e], 0.0);
    EXPECT_LE(r.expression_weights[e], 1.0);
  }
  const double with = rms_after_similarity(r.V, smiling), neutral_error = rms_after_similarity(r.V_neutral, neutral);
  o.expressions = false;
  const auto id_only = reconstruct::fit_to_landmarks(m, pts, 640, 640, o, "synthetic");
  const double without = rms_after_similarity(id_only.V, smiling);
  EXPECT_EQ(id_only.expression_weights.size(), 0);
  // The smile explained by the expression fits the face far better than identity alone, and
  // the neutral written without it is the person's own.
  EXPECT_LT(with, 0.5 * without) << "with " << with << " without " << without;
  EXPECT_LT(neutral_error, 0.5 * rms_after_similarity(m.mean.V, neutral)) << neutral_error;
}

TEST(Reconstruct, TheLandmarkNoiseIsMeasuredAndThePriorFollowsIt) {
  const auto& m = sample_model();
  const Eigen::MatrixXd V = face_of(m, {0.7, -0.5});
  const reconstruct::Camera c = turned_camera(10);
  auto pts = project_points(m, V, c, /*jaw=*/false);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 2.0);  // px per coordinate
  for (Eigen::Index i = 0; i < pts.P.rows(); ++i) pts.P.row(i) += Eigen::RowVector2d(noise(rng), noise(rng));
  const auto r = reconstruct::fit_to_landmarks(m, pts, 640, 640, {}, "noisy");
  EXPECT_GT(r.noise_px, 1.3);
  EXPECT_LT(r.noise_px, 2.8);
  EXPECT_NEAR(r.sigma_px, r.noise_px, 0.25 * r.noise_px);  // the fit assumed what it measured
  EXPECT_GT(r.passes, 1);
  EXPECT_LE(r.coefficients.norm(), r.coefficient_norm_p99);
}

TEST(Reconstruct, RobustWeightsLetOneMisplacedLandmarkGo) {
  const auto& m = sample_model();
  const Eigen::MatrixXd V = face_of(m, {0.8});
  const reconstruct::Camera c = turned_camera(5);
  auto pts = project_points(m, V, c, /*jaw=*/false);
  const Eigen::MatrixX2d exact = pts.P;
  pts.P.row(10) += Eigen::RowVector2d(35, -25);  // one point clicked 43 px off
  reconstruct::FitOptions o;
  const auto plain = reconstruct::fit_to_landmarks(m, pts, 640, 640, o, "outlier");
  o.robust_c = 2;
  const auto robust = reconstruct::fit_to_landmarks(m, pts, 640, 640, o, "outlier");
  // The other points: fitted closer with the misplaced one let go; it alone stays far off.
  auto others = [&](const reconstruct::FitResult& r) {
    double e = 0;
    for (Eigen::Index i = 0; i < exact.rows(); ++i)
      if (i != 10) e += (r.projected.row(i) - (exact.row(i) - Eigen::RowVector2d(0.5, 0.5))).norm();
    return e / double(exact.rows() - 1);
  };
  EXPECT_LT(others(robust), 0.5 * others(plain)) << others(robust) << " vs " << others(plain);
  EXPECT_GT(robust.errors()[10], 30);
  EXPECT_LT(rms_after_similarity(robust.V, V), rms_after_similarity(plain.V, V));
}

TEST(Reconstruct, RecoversAFaceFromItsProjectedLandmarksOrthographic) {
  const auto& m = sample_model();
  const Eigen::MatrixXd V = face_of(m, {1.2, -0.8, 0.6, 0.0, -0.5, 0.4, 0.7, -0.3});
  reconstruct::Camera c;
  c.R = rotation(20, 6, -3);
  c.t << 12, -8, 0;
  c.scale = 2.5;
  c.cx = c.cy = 320;
  const auto pts = project_points(m, V, c, /*jaw=*/false);
  ASSERT_EQ(pts.P.rows(), 51);
  reconstruct::FitOptions o;
  o.sigma = 0.002;  // exact landmarks
  const auto r = reconstruct::fit_to_landmarks(m, pts, 640, 640, o, "synthetic");
  EXPECT_LT(r.errors().mean(), 0.3);  // px
  const double mean_error = rms_after_similarity(m.mean.V, V), fit_error = rms_after_similarity(r.V, V);
  EXPECT_GT(mean_error, 1.0);  // mm: the true face is far from the mean ...
  EXPECT_LT(fit_error, 0.25 * mean_error) << "mean " << mean_error << " fit " << fit_error;  // ... the fit is not
  const Eigen::Vector3d ypr = r.camera.yaw_pitch_roll();
  EXPECT_NEAR(ypr.x(), 20, 1.5);
  EXPECT_NEAR(ypr.y(), 6, 1.5);
  EXPECT_NEAR(ypr.z(), -3, 1.5);
}

TEST(Reconstruct, RecoversFaceAndPoseWithAPerspectiveCamera) {
  const auto& m = sample_model();
  const Eigen::MatrixXd V = face_of(m, {-1.0, 0, 0.9 /* joy */, 0, 0, 0, 0.5});
  reconstruct::Camera c;
  c.kind = reconstruct::Camera::Kind::perspective;
  c.R = rotation(-12, 3, 0);
  c.t << 5, 10, -900;
  c.focal = 2000;
  c.cx = c.cy = 320;
  // (Without the jaw line: seen in perspective, its points are the outline, not fixed points.)
  const auto pts = project_points(m, V, c, /*jaw=*/false);
  reconstruct::FitOptions o;
  o.camera = reconstruct::Camera::Kind::perspective;
  o.focal = 2000;
  o.sigma = 0.002;
  const auto r = reconstruct::fit_to_landmarks(m, pts, 640, 640, o, "synthetic");
  EXPECT_LT(r.errors().mean(), 0.5);
  // Known focal length: the size is known too, so compare directly.
  EXPECT_LT(rms_distance(r.V, V), 0.3 * rms_distance(m.mean.V, V));
  EXPECT_NEAR((r.camera.t - c.t).norm(), 0, 25);  // mm, mostly depth
  EXPECT_NEAR(r.camera.yaw_pitch_roll().x(), -12, 1.5);
  EXPECT_NEAR(r.camera.yaw_pitch_roll().y(), 3, 1.5);
}

TEST(Reconstruct, JawPointsSpacedOtherwiseAlongTheOutlineHardlyMoveTheFit) {
  // The jaw line is an outline: another annotator spaces its points otherwise along it. Each
  // jaw point but the chin slid 40 % of the way to its chin-side neighbour (along the outline,
  // 4-14 px here) should change the face little: the fit weighs a jaw point's error along the
  // outline at jaw_slide (0.2) of its error across it. As fixed points (jaw_slide 1) they pull
  // (measured: 0.03 mm moved with sliding, 0.70 mm fixed).
  const auto& m = sample_model();
  const Eigen::MatrixXd V = face_of(m, {1.0, -0.7});
  const reconstruct::Camera c = turned_camera(10);
  const auto exact = project_points(m, V, c, /*jaw=*/true);
  auto slid = exact;
  double shift = 0;
  for (int k = 1; k <= 17; ++k) {
    if (k == 9) continue;
    const int toward = k < 9 ? k + 1 : k - 1;  // rows are iBUG k - 1
    slid.P.row(k - 1) = exact.P.row(k - 1) + 0.4 * (exact.P.row(toward - 1) - exact.P.row(k - 1));
    shift = std::max(shift, (slid.P.row(k - 1) - exact.P.row(k - 1)).norm());
  }
  ASSERT_GT(shift, 4);
  auto moved_by_sliding = [&](double jaw_slide) {
    reconstruct::FitOptions o;
    o.jaw_slide = jaw_slide;
    const auto a = reconstruct::fit_to_landmarks(m, exact, 640, 640, o, "exact jaw");
    const auto b = reconstruct::fit_to_landmarks(m, slid, 640, 640, o, "slid jaw");
    return rms_after_similarity(b.V, a.V);
  };
  const double sliding = moved_by_sliding(0.2), fixed = moved_by_sliding(1);
  std::printf("jaw points slid along the outline: the face moves %.2f mm sliding, %.2f mm as fixed points\n", sliding, fixed);
  EXPECT_LT(sliding, 0.5 * fixed) << "sliding " << sliding << " mm, fixed " << fixed << " mm";
  reconstruct::FitOptions bad;
  bad.jaw_slide = 1.5;
  EXPECT_NE(error_of([&] { reconstruct::fit_to_landmarks(m, exact, 640, 640, bad, "x.pts"); }).find("jaw_slide"), std::string::npos);
}

TEST(Reconstruct, FeatureOffsetsTakeAnotherConventionsBrowsOutOfTheShape) {
  // Another annotator marks the brows on their upper edge: all ten brow points 8 px (3.2 mm)
  // higher. Without feature offsets the fit bends the face to follow; with them the brows'
  // shift is taken as the convention's, and the face moves less than half as much (measured:
  // 0.99 mm without, 0.44 with). On the model's own points the offsets' spread falls to its
  // floor and the face is as without them (0.007 mm apart).
  const auto& m = sample_model();
  const Eigen::MatrixXd V = face_of(m, {1.0, -0.7});
  const reconstruct::Camera c = turned_camera(10);
  const auto exact = project_points(m, V, c, /*jaw=*/true);
  auto raised = exact;
  for (int k = 18; k <= 27; ++k) raised.P(k - 1, 1) -= 8;  // image y points down
  reconstruct::FitOptions plain, offsets;
  offsets.feature_offsets = true;
  const auto a = reconstruct::fit_to_landmarks(m, exact, 640, 640, plain, "exact");
  const auto b = reconstruct::fit_to_landmarks(m, raised, 640, 640, plain, "raised brows");
  const auto a2 = reconstruct::fit_to_landmarks(m, exact, 640, 640, offsets, "exact, offsets");
  const auto b2 = reconstruct::fit_to_landmarks(m, raised, 640, 640, offsets, "raised brows, offsets");
  const double bent = rms_after_similarity(b.V, a.V), kept = rms_after_similarity(b2.V, a2.V);
  std::printf("brows marked 8 px higher: the face moves %.3f mm without feature offsets, %.3f with them; "
              "tau %.4f h (exact) / %.4f h (raised); brows' offset up %.2f / %.2f mm; exact fits %.3f mm apart\n",
              bent, kept, a2.feature_offset_tau, b2.feature_offset_tau, b2.feature_offsets(0, 1), b2.feature_offsets(1, 1),
              rms_after_similarity(a2.V, a.V));
  EXPECT_LT(kept, 0.5 * bent);
  EXPECT_GT(bent, 0.2);
  ASSERT_EQ(b2.feature_offsets.rows(), landmarks::ibug::kFeatureCount);
  // Features 0 and 1, the brows: shifted up (+y, the model's mm), by a third of the 3.2 mm (one
  // spread for all eight features, six of which did not move; measured 1.19 and 1.03).
  EXPECT_GT(b2.feature_offsets(0, 1), 0.8);
  EXPECT_GT(b2.feature_offsets(1, 1), 0.8);
  EXPECT_LT(a2.feature_offset_tau, 0.005);
  EXPECT_LT(rms_after_similarity(a2.V, a.V), 0.05);
  EXPECT_EQ(a.feature_offset_tau, 0);  // off by default
  EXPECT_EQ(landmarks::ibug::feature_of(9), -1);
  EXPECT_EQ(landmarks::ibug::feature_of(18), 0);
  EXPECT_EQ(landmarks::ibug::feature_of(36), 3);
  EXPECT_EQ(landmarks::ibug::feature_of(68), 7);
}

TEST(Reconstruct, TextureTakesThePhotosColoursWhereTheFaceIsSeen) {
  const auto& m = sample_model();
  reconstruct::Camera c;
  c.R = rotation(-15, 0, 0);
  c.t << 0, 0, 0;
  c.scale = 2.5;
  c.cx = c.cy = 320;
  const auto pts = project_points(m, m.mean.V, c, false);
  // A "photo" whose colour says where each pixel is.
  Image photo;
  photo.width = photo.height = 640;
  photo.channels = 3;
  photo.pixels.resize(640 * 640 * 3);
  for (int y = 0; y < 640; ++y)
    for (int x = 0; x < 640; ++x) {
      std::uint8_t* p = photo.at(x, y);
      p[0] = std::uint8_t(x * 255 / 639);
      p[1] = std::uint8_t(y * 255 / 639);
      p[2] = 90;
    }
  reconstruct::ReconstructOptions o;
  o.fit.sigma = 0.002;
  o.texture_size = 512;
  const auto r = reconstruct::reconstruct(m, photo, pts, o, "gradient.png");
  ASSERT_EQ(r.face.texture.width, 512);
  EXPECT_GT(r.texture.seen, 0.6);
  EXPECT_GT(r.texture.mirrored, 0.01);  // the side turned away takes its mirror's colour
  int checked = 0, off = 0;
  for (Eigen::Index v = 0; v < r.face.V.rows(); v += 13) {
    if (r.texture.visibility[v] < 1) continue;
    const Eigen::Vector2d uv = r.fit.camera.project(r.face.V.row(v).transpose());
    const int tx = std::clamp(int(r.face.TC(v, 0) * 512), 0, 511), ty = std::clamp(int((1 - r.face.TC(v, 1)) * 512), 0, 511);
    const std::uint8_t* t = r.face.texture.at(tx, ty);
    ++checked;
    if (std::abs(t[0] - uv.x() / 639 * 255) > 6 || std::abs(t[1] - uv.y() / 639 * 255) > 6 || t[2] != 90) ++off;
  }
  EXPECT_GT(checked, 300);
  EXPECT_LT(off, checked / 50) << off << " of " << checked << " seen vertices do not have their pixel's colour";
  // A face from a photo re-loads as a textured template mesh.
  const fs::path out = test::scratch("reconstruct-texture") / "face.glb";
  io::write_mesh(out, r.face);
  const Mesh back = io::read_mesh(out);
  EXPECT_EQ(back.V.rows(), 9648);
  EXPECT_EQ(back.texture.width, 512);
}

TEST(Reconstruct, RefusesLandmarksOutsideTheImageAndAPerspectiveWithoutFocal) {
  const auto& m = sample_model();
  reconstruct::Camera c;
  c.scale = 2.5;
  c.cx = c.cy = 320;
  auto pts = project_points(m, m.mean.V, c, true);
  pts.P(30, 0) = 700;
  const std::string outside = error_of([&] { reconstruct::fit_to_landmarks(m, pts, 640, 640, {}, "p.png"); });
  EXPECT_NE(outside.find("landmark 31"), std::string::npos) << outside;
  EXPECT_NE(outside.find("outside the 640x640 image"), std::string::npos) << outside;
  reconstruct::FitOptions o;
  o.camera = reconstruct::Camera::Kind::perspective;
  EXPECT_NE(error_of([&] { reconstruct::fit_to_landmarks(m, project_points(m, m.mean.V, c, true), 640, 640, o, "p.png"); })
                .find("focal"),
            std::string::npos);
}

TEST(Reconstruct, CliWritesATexturedFaceAndAReportAndRefusesBadInput) {
  const auto& m = sample_model();
  const fs::path dir = test::scratch("reconstruct-cli");
  reconstruct::write_model(dir / "model.glb", m);
  const reconstruct::Camera c = turned_camera(10);
  const auto pts = project_points(m, m.mean.V, c, true);
  auto write_pts = [&](const fs::path& p, const landmarks::Points2D& q, int count) {
    std::ofstream f(p);
    f << "version: 1\nn_points: " << count << "\n{\n";
    for (int i = 0; i < count; ++i) f << q.P(i % q.P.rows(), 0) << " " << q.P(i % q.P.rows(), 1) << "\n";
    f << "}\n";
  };
  write_pts(dir / "photo.pts", pts, 68);
  Image photo;
  photo.width = photo.height = 640;
  photo.channels = 3;
  photo.pixels.assign(640 * 640 * 3, 170);
  write_image(dir / "photo.png", photo);
  const std::string base = "reconstruct '" + (dir / "photo.png").string() + "' --model '" + (dir / "model.glb").string() + "'";
  auto r = test::run_cli(base + " --landmarks '" + (dir / "photo.pts").string() + "' -o '" + (dir / "face.glb").string() +
                         "' --report '" + (dir / "report.json").string() + "' --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Mesh face = io::read_mesh(dir / "face.glb");
  EXPECT_EQ(face.V.rows(), 9648);
  EXPECT_FALSE(face.texture.empty());
  const auto report = nlohmann::json::parse(read_file(dir / "report.json"));
  EXPECT_EQ(report["landmarks"].size(), 68u);
  EXPECT_LT(report["reprojection_px"]["mean"].get<double>(), 2.0);
  EXPECT_FALSE(report.contains("feature_offsets"));
  // --feature-offsets reports each feature's shift and the spread measured.
  r = test::run_cli(base + " --landmarks '" + (dir / "photo.pts").string() + "' --feature-offsets -o '" +
                    (dir / "face-offsets.glb").string() + "' --report '" + (dir / "report-offsets.json").string() + "' --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto with_offsets = nlohmann::json::parse(read_file(dir / "report-offsets.json"));
  ASSERT_TRUE(with_offsets.contains("feature_offsets")) << with_offsets.dump();
  EXPECT_EQ(with_offsets["feature_offsets"]["offsets"].size(), std::size_t(landmarks::ibug::kFeatureCount));
  EXPECT_LT(with_offsets["feature_offsets"]["tau_h"].get<double>(), 0.005);  // the model's own points
  EXPECT_LT(with_offsets["reprojection_px"]["mean"].get<double>(), 2.0);
  // The face from the photo takes a rig's expressions by transfer, like a scan.
  rig::write_rig(dir / "rig.glb", test::sample_rig(2));
  r = test::run_cli("transfer '" + (dir / "rig.glb").string() + "' --to '" + (dir / "face.glb").string() + "' -o '" +
                    (dir / "face-rig.glb").string() + "' --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const rig::Rig animated = rig::read_rig(dir / "face-rig.glb");
  EXPECT_EQ(animated.shapes.size(), test::sample_rig(2).shapes.size());
  EXPECT_GT(animated.find("joy")->D.rowwise().norm().maxCoeff(), 1.0);  // mm: it smiles
  EXPECT_FALSE(animated.neutral.texture.empty());

  // A wrong point count, landmarks outside the image, an unreadable image: errors, no file.
  write_pts(dir / "wrong.pts", pts, 60);
  r = test::run_cli(base + " --landmarks '" + (dir / "wrong.pts").string() + "' -o '" + (dir / "bad1.glb").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("60"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("wrong.pts"), std::string::npos) << r.output;
  auto far = pts;
  far.P.col(0).array() += 900;
  write_pts(dir / "far.pts", far, 68);
  r = test::run_cli(base + " --landmarks '" + (dir / "far.pts").string() + "' -o '" + (dir / "bad2.glb").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("outside the 640x640 image"), std::string::npos) << r.output;
  write_file_atomically(dir / "broken.png", "not a png at all");
  r = test::run_cli("reconstruct '" + (dir / "broken.png").string() + "' --model '" + (dir / "model.glb").string() +
                    "' --landmarks '" + (dir / "photo.pts").string() + "' -o '" + (dir / "bad3.glb").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("broken.png"), std::string::npos) << r.output;
  for (const char* f : {"bad1.glb", "bad2.glb", "bad3.glb"}) EXPECT_FALSE(fs::exists(dir / f)) << f;
}

TEST(ReconstructShared, SimDevPhotoFitsWithinAFewPixelsAndBeatsTheMeanOnItsCoefficients) {
  FACERIG_REQUIRE_SHARED("sim-dev/photo-ict-s001");
  FACERIG_REQUIRE_SHARED("ict");
  const fs::path d = test::shared_data() / "sim-dev/photo-ict-s001";
  const auto model = reconstruct::import_ict_model(test::shared_data() / "ict", 50);
  const auto truth = nlohmann::json::parse(read_file(d / "gt/truth.json"));
  const auto r = reconstruct::reconstruct(model, read_image(d / "photo.png"), landmarks::read_pts(d / "photo.pts"), {},
                                          (d / "photo.png").string());
  EXPECT_LT(r.fit.errors().mean(), 3.0);  // px
  EXPECT_NEAR(r.fit.camera.yaw_pitch_roll().x(), truth["pose"]["yaw_deg"].get<double>(), 4);
  // The face the truth's first 50 coefficients make (the person uses 60; the shared copy has
  // 50): the fit is closer to it than the mean is.
  Eigen::VectorXd c(50);
  for (int k = 0; k < 50; ++k) c[k] = truth["identity"]["coefficients"][std::size_t(k)].get<double>();
  const Eigen::MatrixXd V = reconstruct::model_shape(model, c);
  EXPECT_LT(rms_after_similarity(r.face.V, V), 0.7 * rms_after_similarity(model.mean.V, V));
  EXPECT_GT(r.texture.seen, 0.7);
}
