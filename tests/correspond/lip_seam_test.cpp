// put_lips_in_seam on a literal sheet: a crease 2 mm deep across a flat face, the inner-lip
// points clicked 1.5 mm above it.
#include <gtest/gtest.h>

#include <cmath>

#include "correspond/lip_seam.h"
#include "geometry/mesh_query.h"
#include "test_support.h"

using namespace facerig;

namespace {

constexpr double kCrease = -40.0;  // y of the crease (mm)

// A sheet facing +z over x in [-60, 60], y in [-90, 60], 0.5 mm apart: z = -2 exp(-((y - crease) / 1.5)^2),
// with the rows of `slit_rows` (y) left out (no return).
Mesh crease_sheet(bool slit) {
  const double step = 0.5;
  const int nx = 241, ny = 301;
  Mesh m;
  m.V.resize(nx * ny, 3);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = -60 + i * step, y = -90 + j * step;
      m.V.row(j * nx + i) << x, y, -2.0 * std::exp(-std::pow((y - kCrease) / 1.5, 2));
    }
  std::vector<Eigen::RowVector3i> f;
  for (int j = 0; j + 1 < ny; ++j) {
    const double y = -90 + (j + 0.5) * step;
    if (slit && std::abs(y - kCrease) < 0.6) continue;
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      f.emplace_back(a, b, d), f.emplace_back(a, d, c);
    }
  }
  m.F.resize(Eigen::Index(f.size()), 3);
  for (std::size_t k = 0; k < f.size(); ++k) m.F.row(Eigen::Index(k)) = f[k];
  return m;
}

// Eyes at y 30 (60 mm apart), chin at -70: h = 100, the face frame the sheet's own axes.
landmarks::Landmarks face(double upper_y, double lower_y) {
  landmarks::Landmarks lm;
  auto at = [&](const char* name, double x, double y) { lm.P.row(landmarks::index_of(name)) << x, y, 0.0; };
  for (int k = 0; k < landmarks::kCount; ++k) lm.P.row(k) << 0.0, 0.0, 0.0;
  at("eye_outer_r", -30, 30), at("eye_outer_l", 30, 30), at("nose_bridge", 0, 30), at("chin", 0, -70);
  at("lip_upper_outer_r", -8, kCrease + 8), at("lip_lower_outer_r", -8, kCrease - 8);
  for (const auto& [side, x] : {std::pair{"r", -10.0}, std::pair{"c", 0.0}, std::pair{"l", 10.0}}) {
    at(("lip_upper_inner_" + std::string(side)).c_str(), x, upper_y);
    at(("lip_lower_inner_" + std::string(side)).c_str(), x, lower_y);
  }
  return lm;
}

}  // namespace

TEST(LipSeam, ClosedLipsClickedOnOneLipMoveIntoTheCrease) {
  const Mesh sheet = crease_sheet(false);
  const geometry::MeshQuery q(sheet.V, sheet.F);
  landmarks::Landmarks lm = face(kCrease + 1.5, kCrease + 1.2);
  const correspond::LipSeamOptions o;
  const auto rep = correspond::put_lips_in_seam(lm, q, o);
  ASSERT_EQ(rep.moved.size(), 6u);
  const double parting = o.parting * 100;  // h = 100 mm
  for (const char* side : {"r", "c", "l"}) {
    const Eigen::RowVector3d u = lm[landmarks::index_of("lip_upper_inner_" + std::string(side))];
    const Eigen::RowVector3d l = lm[landmarks::index_of("lip_lower_inner_" + std::string(side))];
    EXPECT_NEAR(u.y(), kCrease + parting, 0.16) << side;  // within a profile step (0.15 mm)
    EXPECT_NEAR(l.y(), kCrease - parting, 0.16) << side;
    EXPECT_NEAR(u.z(), -2.0 * std::exp(-std::pow((u.y() - kCrease) / 1.5, 2)), 0.05) << side;  // on the sheet
  }
}

TEST(LipSeam, ASlitIsTheCreaseAndEachPointStaysOnItsOwnLip) {
  const Mesh sheet = crease_sheet(true);
  const geometry::MeshQuery q(sheet.V, sheet.F);
  landmarks::Landmarks lm = face(kCrease - 2.0, kCrease - 2.5);  // both clicked on the lower lip
  correspond::put_lips_in_seam(lm, q);
  const Eigen::RowVector3d u = lm[landmarks::index_of("lip_upper_inner_c")];
  const Eigen::RowVector3d l = lm[landmarks::index_of("lip_lower_inner_c")];
  EXPECT_GT(u.y(), kCrease);   // above the slit
  EXPECT_LT(l.y(), kCrease);   // below it
  EXPECT_LT(u.y() - l.y(), 2.0);
}

TEST(LipSeam, AnOpenMouthIsLeftAlone) {
  const Mesh sheet = crease_sheet(false);
  const geometry::MeshQuery q(sheet.V, sheet.F);
  landmarks::Landmarks lm = face(kCrease + 3.0, kCrease - 3.0);  // 6 mm apart: over 0.04 h
  const landmarks::Landmarks before = lm;
  EXPECT_TRUE(correspond::put_lips_in_seam(lm, q).moved.empty());
  EXPECT_EQ(lm.P, before.P);
}
