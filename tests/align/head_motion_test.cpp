// Head motion from the face's stable region and the skin over the skull: exact for a head that
// only moved; an upper face stretched by an expression misleads the face alone, and the skull's
// skin pulls the fit back towards the truth.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "align/head_motion.h"
#include "align/rigid.h"
#include "core/files.h"
#include "core/error.h"
#include "correspond/correspond.h"
#include "correspond/subject.h"
#include "geometry/mesh_query.h"
#include "io/subject.h"
#include "landmarks/facerig48.h"
#include "test_support.h"
#include <nlohmann/json.hpp>

using namespace facerig;

namespace {
// A closed triaxial ellipsoid (radii r about c), a UV grid of rings by segments.
Mesh ellipsoid(const Eigen::Vector3d& c, const Eigen::Vector3d& r, int rings = 40, int segments = 80) {
  Mesh m;
  m.V.resize(2 + (rings - 1) * segments, 3);
  m.V.row(0) = (c + Eigen::Vector3d(0, r.y(), 0)).transpose();
  m.V.row(1) = (c - Eigen::Vector3d(0, r.y(), 0)).transpose();
  auto id = [&](int ring, int seg) { return 2 + (ring - 1) * segments + (seg % segments); };
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double th = M_PI * i / rings, ph = 2 * M_PI * j / segments;
      m.V.row(id(i, j)) =
          (c + Eigen::Vector3d(r.x() * std::sin(th) * std::sin(ph), r.y() * std::cos(th), r.z() * std::sin(th) * std::cos(ph)))
              .transpose();
    }
  std::vector<Eigen::Vector3i> F;
  for (int j = 0; j < segments; ++j) {
    F.push_back({0, id(1, j + 1), id(1, j)});
    F.push_back({1, id(rings - 1, j), id(rings - 1, j + 1)});
    for (int i = 1; i + 1 < rings; ++i) {
      F.push_back({id(i, j), id(i, j + 1), id(i + 1, j)});
      F.push_back({id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)});
    }
  }
  m.F.resize(Eigen::Index(F.size()), 3);
  for (std::size_t k = 0; k < F.size(); ++k) m.F.row(Eigen::Index(k)) = F[k].transpose();
  return m;
}

double apart_mm(const align::RigidTransform& a, const align::RigidTransform& b, const Eigen::MatrixXd& V) {
  return (a.apply(V) - b.apply(V)).rowwise().norm().mean();
}
}  // namespace

TEST(HeadMotion, TheSkullsSkinPullsBackWhatAStretchedForeheadDoesToTheFacesFit) {
  const io::Subject s = io::read_subject(test::sample_subject());
  const io::Capture n = io::load_capture(s, *s.find("neutral"));
  const Eigen::MatrixXd P0 = correspond::correspond(n.mesh, n.landmarks, {}, "neutral").mesh.V;
  const double h = landmarks::face_size(landmarks::template_landmarks(P0));
  const Eigen::RowVector3d c = P0.colwise().mean();
  // The skull: an ellipsoid behind the face, as wide as the head, and two ears on its sides,
  // seen whole by the "scanner". (Without the ears the back of the head is a smooth cap that pins
  // the translation but hardly the turns: the fit then lies between the face's and the truth.)
  const Eigen::Vector3d centre = c.transpose() + Eigen::Vector3d(0, 0.3 * h, -1.1 * h);
  Mesh skull = ellipsoid(centre, Eigen::Vector3d(0.9, 1.5, 1.2) * h);
  for (double side : {-1.0, 1.0}) {
    const Mesh ear = ellipsoid(centre + Eigen::Vector3d(side * 0.9 * h, -0.2 * h, 0), Eigen::Vector3d(0.2, 0.45, 0.3) * h, 16, 32);
    Mesh both;
    both.V.resize(skull.V.rows() + ear.V.rows(), 3);
    both.V << skull.V, ear.V;
    both.F.resize(skull.F.rows() + ear.F.rows(), 3);
    both.F << skull.F, (ear.F.array() + int(skull.V.rows())).matrix();
    skull = both;
  }
  // The expression: the upper face stretches upwards by 5 % (the forehead lifts about 4 mm, the
  // eye corners 1, every stable point a little: nothing a robust fit can set aside) and the jaw
  // drops 6 mm; then the head turns 3 degrees and moves.
  const double mouth_y = P0(landmarks::index_of("mouth_corner_l"), 1);
  Eigen::MatrixXd E = P0;
  for (Eigen::Index i = 0; i < E.rows(); ++i) {
    const double y = P0(i, 1);
    if (y > mouth_y) E(i, 1) += 0.02 * (y - mouth_y);
    if (y < mouth_y) E(i, 1) -= 6 * std::min(1.0, (mouth_y - y) / (0.3 * h));
  }
  align::RigidTransform truth;
  truth.R = Eigen::AngleAxisd(3 * M_PI / 180, Eigen::Vector3d(0.4, 1, 0.2).normalized()).toRotationMatrix();
  truth.t = Eigen::Vector3d(2, -3, 4);
  const Eigen::MatrixXd Pk = truth.apply(E);
  Mesh moved_skull = skull;
  moved_skull.V = truth.apply(skull.V);
  const geometry::MeshQuery scan_k(moved_skull.V, moved_skull.F);

  const align::HeadReference ref = align::head_reference(P0, skull);
  EXPECT_GT(ref.skull_found, 1000);  // the back and top of the head and the ears; the front is too near the face
  EXPECT_LT(ref.skull_found, skull.V.rows());
  // A head that only moved: the joint fit is exact (its Jacobians and the centred steps are right).
  const align::HeadMotion rigid = align::head_motion(ref, truth.apply(P0), scan_k);
  EXPECT_LT(apart_mm(rigid.T, truth, P0), 1e-5);
  EXPECT_LT(rigid.skull_rms, 1e-5);
  // The expression: the face alone is misled; the skull's skin brings it back most of the way.
  const align::HeadMotion with_skull = align::head_motion(ref, Pk, scan_k);
  align::HeadReference face_only = ref;
  face_only.skull.resize(0, 3);
  const align::HeadMotion face_alone = align::head_motion(face_only, Pk, scan_k);
  const double e_face = apart_mm(face_alone.T, truth, P0), e_skull = apart_mm(with_skull.T, truth, P0);
  std::printf("head motion error over the face: stable region alone %.3f mm, with the skull %.3f mm (%d points)\n",
              e_face, e_skull, with_skull.skull_points);
  EXPECT_GT(e_face, 1.0);  // the stretched forehead pulls the face's fit
  EXPECT_LT(e_skull, 0.75 * e_face);
  EXPECT_GT(with_skull.skull_points, 1000);
  EXPECT_EQ(face_alone.skull_points, 0);
}

TEST(HeadMotion, AScanOfTheFaceAloneLeavesTheStableRegionToDecide) {
  const io::Subject s = io::read_subject(test::sample_subject());
  const io::Capture n = io::load_capture(s, *s.find("neutral"));
  // A scan of the face alone (the corresponded face itself): no skull points.
  const Mesh face_scan = correspond::correspond(n.mesh, n.landmarks, {}, "neutral").mesh;
  const Eigen::MatrixXd& P0 = face_scan.V;
  const align::HeadReference ref = align::head_reference(P0, face_scan);
  EXPECT_EQ(ref.skull.rows(), 0);
  EXPECT_EQ(ref.skull_found, 0);
  align::RigidTransform T;
  T.R = Eigen::AngleAxisd(2 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.t = Eigen::Vector3d(1, 2, 3);
  const Eigen::MatrixXd Pk = T.apply(P0);
  const geometry::MeshQuery q(T.apply(P0), face_scan.F);
  const align::HeadMotion m = align::head_motion(ref, Pk, q);
  EXPECT_LT(apart_mm(m.T, T, P0), 1e-6);
  EXPECT_EQ((m.T.R - align::stable_region_motion(align::face_reference(P0), Pk).T.R).norm(), 0.0);
  EXPECT_EQ(m.skull_points, 0);
  // A capture in another topology is refused with the counts.
  EXPECT_THROW(align::head_motion(ref, Pk.topRows(100), q), Error);
}

TEST(HeadMotion, TheSampleSubjectsHeadMotionComesCloserToTheTruthWithTheSidesOfItsHead) {
  // The sample's scans reach beyond the face to the sides of the head (the skull points there);
  // each expression's head motion, estimated with the correspondence, against gt/truth.json,
  // and against the stable region alone on the same tracked faces.
  const io::Subject s = io::read_subject(test::sample_subject());
  const auto truth = nlohmann::json::parse(read_file(test::sample_subject() / "gt/truth.json"));
  const auto captures = correspond::correspond_subject(s, {}, false, {}, false);
  const Eigen::MatrixXd& P0 = captures.front().result.mesh.V;
  const align::HeadReference face_only = align::face_reference(P0);
  double with_skull = 0, face_alone = 0;
  int n = 0;
  for (const auto& c : captures) {
    if (c.name == "neutral") continue;
    ASSERT_TRUE(c.head.has_value()) << c.name;
    EXPECT_GT(c.head->skull_points, 300) << c.name;
    const auto& m = truth["captures"][c.name]["rigid_motion"];
    align::RigidTransform gt;
    for (int i = 0; i < 3; ++i) {
      gt.t[i] = m["translation"][i].get<double>();
      for (int j = 0; j < 3; ++j) gt.R(i, j) = m["rotation"][i][j].get<double>();
    }
    with_skull += apart_mm(c.head->T, gt, P0);
    face_alone += apart_mm(align::stable_region_motion(face_only, c.result.mesh.V).T, gt, P0);
    ++n;
  }
  with_skull /= n, face_alone /= n;
  std::printf("sample subject, mean head motion error over %d expressions: %.3f mm with the skull's skin, %.3f "
              "with the stable region alone\n", n, with_skull, face_alone);
  EXPECT_LT(with_skull, face_alone);
  EXPECT_LT(with_skull, 0.7);
}
