// Expressions tracked from the neutral (correspond/track.h): a known smooth warp recovered,
// holes that change nothing around them, landmark noise that moves nothing far, and the
// sample subject's drift against its ground truth, per method.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <random>

#include "core/files.h"
#include "correspond/correspond.h"
#include "correspond/drift.h"
#include "correspond/subject.h"
#include "correspond/track.h"
#include "geometry/mesh_query.h"
#include "io/mesh_io.h"
#include "io/subject.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {

// The sample subject's neutral, corresponded once, and its precomputation.
struct Neutral {
  io::Capture capture;
  correspond::CorrespondResult result;
  correspond::TrackPrecomputation pre;
};
const Neutral& neutral() {
  static const Neutral n = [] {
    const io::Subject s = io::read_subject(test::sample_subject());
    Neutral out{io::load_capture(s, *s.find("neutral")), {}, {}};
    out.result = correspond::correspond(out.capture.mesh, *out.capture.surface, out.capture.landmarks, {}, "neutral");
    out.pre = correspond::track_precomputation(out.result.mesh.V, out.result.mesh.F);
    return out;
  }();
  return n;
}

// A smooth warp of space (mm): a turn of the head, a broad bump that pushes the cheek out and
// slides it down, and a stretch under the mouth.
Eigen::RowVector3d warp(const Eigen::RowVector3d& p, const Eigen::RowVector3d& centre, double h) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.3, 1, 0.1).normalized()).toRotationMatrix();
  const Eigen::RowVector3d q = p - centre;
  const Eigen::RowVector3d cheek = centre + Eigen::RowVector3d(0.3 * h, -0.1 * h, 0);
  const double g = std::exp(-(p - cheek).squaredNorm() / (2 * 0.25 * h * 0.25 * h));
  const Eigen::RowVector3d bump = g * Eigen::RowVector3d(0.03 * h, -0.06 * h, 0.045 * h);
  const double below = std::max(0.0, -q.y() / h);
  const Eigen::RowVector3d stretch(0, -0.05 * h * below, 0);
  return centre + (q * R.transpose()) + bump + stretch;
}

// Removes the scan's triangles within `radius` of `centre` (a hole, as a laser shadow makes).
Mesh punch(const Mesh& scan, const Eigen::RowVector3d& centre, double radius) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index f = 0; f < scan.F.rows(); ++f) {
    const Eigen::RowVector3d c = (scan.V.row(scan.F(f, 0)) + scan.V.row(scan.F(f, 1)) + scan.V.row(scan.F(f, 2))) / 3;
    if ((c - centre).norm() > radius) keep.push_back(f);
  }
  Mesh out = scan;
  out.F.resize(Eigen::Index(keep.size()), 3);
  out.FTC.resize(scan.FTC.rows() ? Eigen::Index(keep.size()) : 0, 3);
  for (std::size_t k = 0; k < keep.size(); ++k) {
    out.F.row(Eigen::Index(k)) = scan.F.row(keep[k]);
    if (scan.FTC.rows()) out.FTC.row(Eigen::Index(k)) = scan.FTC.row(keep[k]);
  }
  return out;
}

// Each landmark put back on the scan (closest point), as an annotator clicks.
landmarks::Landmarks on_scan(landmarks::Landmarks lm, const geometry::MeshQuery& q) {
  for (int k = 0; k < landmarks::kCount; ++k)
    if (const auto c = q.closest_point(lm.P.row(k).transpose())) lm.P.row(k) = c->point.transpose();
  return lm;
}

}  // namespace

TEST(Track, ASmoothWarpOfTheNeutralScanIsRecovered) {
  const Neutral& n = neutral();
  const double h = landmarks::face_size(n.capture.landmarks);
  const Eigen::RowVector3d centre = n.capture.landmarks.P.colwise().mean();
  Mesh warped = n.capture.mesh;
  for (Eigen::Index i = 0; i < warped.V.rows(); ++i) warped.V.row(i) = warp(warped.V.row(i), centre, h);
  landmarks::Landmarks lm = n.capture.landmarks;
  for (int k = 0; k < landmarks::kCount; ++k) lm.P.row(k) = warp(lm.P.row(k), centre, h);
  const geometry::MeshQuery q(warped.V, warped.F);
  correspond::TrackReport rep;
  const auto r = correspond::track(n.pre, warped, q, lm, {}, "warped", &rep);
  ASSERT_EQ(r.mesh.V.rows(), 9648);
  EXPECT_TRUE(r.mesh.F == n.result.mesh.F);
  // Where each neutral vertex truly went, and how far the warp (less the head's turn) took it.
  std::vector<double> err, size;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.3, 1, 0.1).normalized()).toRotationMatrix();
  for (Eigen::Index i = 0; i < r.mesh.V.rows(); ++i) {
    const Eigen::RowVector3d p = n.result.mesh.V.row(i), truth = warp(p, centre, h);
    err.push_back((r.mesh.V.row(i) - truth).norm());
    size.push_back((truth - (centre + (p - centre) * R.transpose())).norm());
  }
  const Summary e = summarize(err), s = summarize(size);
  std::printf("warp %.2f mm mean (p95 %.2f) beyond the head's turn; recovered to %.3f mm mean (p95 %.3f); %d unseen\n",
              s.mean, s.p95, e.mean, e.p95, rep.unseen);
  EXPECT_GT(s.mean, 2.0);  // the warp is not small
  EXPECT_LT(e.mean, 0.1 * s.mean);
  EXPECT_LT(e.p95, 0.1 * s.p95);
}

TEST(Track, AHolePunchedIntoACaptureChangesLittleAroundIt) {
  const Neutral& n = neutral();
  const io::Subject s = io::read_subject(test::sample_subject());
  const io::Capture joy = io::load_capture(s, *s.find("joy"));
  const auto whole = correspond::track(n.pre, joy.mesh, *joy.surface, joy.landmarks, {}, "joy");
  // A 16 mm hole in the cheek, away from every landmark, as a laser shadow leaves.
  const double h = landmarks::face_size(joy.landmarks);
  const Eigen::RowVector3d centre =
      0.5 * (joy.landmarks.P.row(landmarks::index_of("cheek_l")) + joy.landmarks.P.row(landmarks::index_of("nose_tip")));
  const Mesh holed = punch(joy.mesh, centre, 8.0);
  ASSERT_LT(holed.F.rows(), joy.mesh.F.rows() - 100);
  const geometry::MeshQuery q(holed.V, holed.F);
  correspond::TrackReport rep;
  const auto r = correspond::track(n.pre, holed, q, joy.landmarks, {}, "joy holed", &rep);
  double worst = 0;
  int near = 0;
  for (Eigen::Index i = 0; i < r.mesh.V.rows(); ++i)
    if ((whole.mesh.V.row(i) - centre).norm() < 8.0 + 0.1 * h) {
      worst = std::max(worst, (r.mesh.V.row(i) - whole.mesh.V.row(i)).norm());
      ++near;
    }
  std::printf("hole: %d vertices within 8 mm + 0.1 h, moved at most %.3f mm; %d unseen\n", near, worst, rep.unseen);
  EXPECT_GT(near, 100);
  EXPECT_GT(rep.unseen, 20);
  EXPECT_LT(worst, 0.5);
}

TEST(Track, LandmarkNoiseOfOneMillimetreMovesNoVertexFar) {
  const Neutral& n = neutral();
  const io::Subject s = io::read_subject(test::sample_subject());
  const io::Capture fear = io::load_capture(s, *s.find("fear"));
  const auto clean = correspond::track(n.pre, fear.mesh, *fear.surface, fear.landmarks, {}, "fear");
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  double worst = 0;
  for (int trial = 0; trial < 3; ++trial) {
    landmarks::Landmarks noisy = fear.landmarks;
    for (int k = 0; k < landmarks::kCount; ++k) {
      Eigen::RowVector3d d(g(rng), g(rng), g(rng));
      noisy.P.row(k) += d.normalized();  // 1 mm in a random direction
    }
    noisy = on_scan(noisy, *fear.surface);
    const auto r = correspond::track(n.pre, fear.mesh, *fear.surface, noisy, {}, "fear noisy");
    worst = std::max(worst, test::worst(r.mesh.V, clean.mesh.V));
  }
  std::printf("1 mm landmark noise: no vertex moved more than %.3f mm\n", worst);
  EXPECT_LT(worst, 1.5);
}

TEST(Track, SampleSubjectDriftIsLowerThanProjectionsAndTheResultLiesOnTheScan) {
  const io::Subject s = io::read_subject(test::sample_subject());
  const fs::path gt = test::sample_subject() / "gt";
  const Mesh gt_neutral = io::read_mesh(gt / "neutral.gt.obj", {.load_texture = false});
  correspond::CorrespondOptions track_opt, project_opt;
  project_opt.method = "project";
  const auto tracked = correspond::correspond_subject(s, track_opt, false);
  const auto projected = correspond::correspond_subject(s, project_opt, false);
  ASSERT_EQ(tracked.size(), projected.size());
  double sum_t = 0, sum_p = 0;
  for (std::size_t k = 1; k < tracked.size(); ++k) {
    const auto& t = tracked[k];
    ASSERT_TRUE(t.tracked);
    EXPECT_EQ(t.result.mesh.V.rows(), 9648);
    EXPECT_TRUE(t.result.mesh.has_per_vertex_uv());
    const Mesh g = io::read_mesh(gt / (t.name + ".gt.obj"), {.load_texture = false});
    const auto dt = correspond::correspondence_drift(tracked[0].result.mesh.V, t.result.mesh.V, gt_neutral, g);
    const auto dp = correspond::correspondence_drift(projected[0].result.mesh.V, projected[k].result.mesh.V, gt_neutral, g);
    std::printf("drift %-9s track %.2f mm (p95 %.2f)  project %.2f mm (p95 %.2f)  residual mean %.3f  unseen %d\n",
                t.name.c_str(), dt.mean, dt.p95, dp.mean, dp.p95, t.result.residual.mean, t.track.unseen);
    sum_t += dt.mean, sum_p += dp.mean;
    EXPECT_LT(dt.mean, 1.0) << t.name;
    EXPECT_LT(dt.p95, 3.0) << t.name;
    EXPECT_LT(t.result.residual.p95, 0.5) << t.name;
  }
  EXPECT_LT(sum_t, sum_p);
}

TEST(FillUnseen, APlaneWithItsMiddleLostComesBackFlat) {
  // A 7 by 7 grid on z = 0, each square split along one diagonal; the middle 3 by 3 vertices
  // are "unseen" and pushed away. The thin-plate continuation of a plane is the plane.
  const int n = 7;
  Eigen::MatrixXd V(n * n, 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) V.row(y * n + x) << x, y, 0;
  const Eigen::MatrixXi F = test::grid_triangles(n);
  const Eigen::MatrixXd truth = V;
  std::vector<bool> seen(std::size_t(n * n), true);
  for (int y = 2; y <= 4; ++y)
    for (int x = 2; x <= 4; ++x) {
      seen[std::size_t(y * n + x)] = false;
      V.row(y * n + x) += Eigen::RowVector3d(0.3, -0.2, 5.0);
    }
  EXPECT_EQ(correspond::fill_unseen(V, F, seen), 9);
  EXPECT_LT(test::worst(V, truth), 1e-9);
  // Nothing unseen, or nothing seen: nothing to continue from, nothing moves.
  Eigen::MatrixXd W = V;
  EXPECT_EQ(correspond::fill_unseen(W, F, std::vector<bool>(std::size_t(n * n), true)), 0);
  EXPECT_EQ(correspond::fill_unseen(W, F, std::vector<bool>(std::size_t(n * n), false)), 0);
  EXPECT_TRUE(W == V);
}

TEST(TrackCli, MethodProjectKeepsThePapersPerScanCorrespondenceAndAnUnknownOneIsRefused) {
  const fs::path out = test::scratch("track_cli");
  const auto track = test::run_cli("correspond --quiet --subject '" + test::sample_subject().string() + "' -o '" +
                                   (out / "track").string() + "'");
  ASSERT_EQ(track.exit_code, 0) << track.output;
  const auto project = test::run_cli("correspond --quiet --method project --subject '" +
                                     test::sample_subject().string() + "' -o '" + (out / "project").string() + "'");
  ASSERT_EQ(project.exit_code, 0) << project.output;
  const auto rt = nlohmann::json::parse(read_file(out / "track" / "report.json"));
  const auto rp = nlohmann::json::parse(read_file(out / "project" / "report.json"));
  EXPECT_EQ(rt["method"], "track");
  EXPECT_EQ(rp["method"], "project");
  EXPECT_TRUE(rt["captures"]["joy"].contains("tracked_from_neutral"));
  EXPECT_GT(rt["captures"]["joy"]["tracked_from_neutral"]["matched"].get<int>(), 8000);
  EXPECT_FALSE(rp["captures"]["joy"].contains("tracked_from_neutral"));
  EXPECT_EQ(rp["captures"]["joy"]["steps"].size(), 4u);  // the paper's four subdivision steps
  const auto bad = test::run_cli("correspond --quiet --method warp --subject '" + test::sample_subject().string() +
                                 "' -o '" + (out / "bad").string() + "'");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--method"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(out / "bad"));
}
