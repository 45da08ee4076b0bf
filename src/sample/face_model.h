// The analytic face behind facerig's sample data: a material domain (u, v) in mm, a
// seeded neutral surface over it, one displacement field per expression and an albedo.
//
// Frame: mm, y up, +z towards a viewer in front, the subject's left at +x. A material
// point (u, v) is the skin point that lies at x = u, y = v on the neutral (a height field
// there, apart from the parted lips); the same (u, v) is the same skin point in every
// expression, which is the ground truth of correspondence.
#pragma once
#include <Eigen/Core>
#include <array>
#include <string_view>

namespace facerig::sample {

enum class Expression { neutral, joy, sadness, fear, anger, surprise, disgust };
inline constexpr std::array<Expression, 7> kExpressions = {
    Expression::neutral, Expression::joy,      Expression::sadness, Expression::fear,
    Expression::anger,   Expression::surprise, Expression::disgust};
std::string_view expression_name(Expression e);

/// The material domain: every material point lies in [u_min, u_max] x [v_min, v_max].
inline constexpr double kUMin = -85, kUMax = 85, kVMin = -120, kVMax = 110;

/// One synthetic person: sizes and places of the features (mm) and colours, all
/// jittered from nominal values by the seed.
struct Identity {
  unsigned seed = 1;
  // Head base: half width A0 at cheek level, lateral fall-off depth Dx and exponent px,
  // forehead recession (radius top_r over top_ry above top_y0), width taper above/below.
  double A0 = 74, Dx = 72, px = 2.4, top_r = 90, top_ry = 120, top_y0 = 30;
  double taper_top = 0.18, taper_bottom = 0.25;
  // Jaw line y = chin_y + (jaw_y - chin_y) |x / jaw_x|^jaw_k; the chin curls back by
  // curl_d over the last curl_l mm above it.
  double chin_y = -86, jaw_x = 56, jaw_y = -50, jaw_k = 2.4, curl_l = 16, curl_d = 18;
  // Eyes: centres (+-eye_x, eye_y), fissure half length eye_half, upper/lower opening,
  // outer corner raised by eye_tilt; socket depth and the eyeball bulge in it.
  double eye_x = 32, eye_y = 30, eye_half = 14.5, eye_up = 5.2, eye_low = 3.8, eye_tilt = 1.0;
  double socket_depth = 11, eye_bulge = 5.5;
  // Brows: inner / peak / outer ends (|x|, y), ridge height.
  double brow_in_x = 15, brow_out_x = 51, brow_in_y = 41, brow_peak_y = 45.5, brow_out_y = 41.5;
  double brow_ridge = 4.5;
  // Nose: nasion, tip and subnasale heights, tip protrusion and width; alae.
  double nasion_y = 35, tip_y = -2, subnasale_y = -15, nose_h = 23, nose_w = 9.5;
  double ala_x = 12.5, ala_y = -9, ala_r = 5.5, ala_h = 8;
  // Mouth: mouth line height, half width (the corners), vermilion heights, lip fullness,
  // the neutral gap between the inner lips at the centre.
  double mouth_y = -35, mouth_w = 24, lip_up_h = 8, lip_low_h = 9.5, lip_up_full = 3.8,
         lip_low_full = 4.6, gap = 2.2;
  // Chin, cheeks, muzzle (the forward mouth region).
  double chin_h = 6, cheek_h = 5, cheek_x = 42, cheek_y = 2, muzzle_h = 10;
  double hairline_y = 84;
  // Colours, linear RGB in [0, 1].
  Eigen::Vector3d skin{0.62, 0.36, 0.25}, lip{0.50, 0.18, 0.14}, brow_hair{0.05, 0.03, 0.02},
      hair{0.06, 0.035, 0.02}, iris{0.10, 0.04, 0.012};
};

/// The identity of a seed (seed 0 is allowed and differs from the nominal face).
Identity make_identity(unsigned seed);

/// True where (u, v) is skin of the sample face (the mesh covers only such points).
bool inside_material(const Identity& id, double u, double v);

/// The inner lip lines: the skin kLipEdge mm above and below the mouth line, where the
/// material meshes' last rows lie and the inner-lip landmarks are placed.
inline constexpr double kLipEdge = 0.25;

/// True where the cells between (u, v) rows straddle the parted lips: the mouth opening
/// cut, |u| < mouth_w on the mouth line.
inline bool in_mouth_cut(const Identity& id, double u_lo, double u_hi) {
  return u_hi > -id.mouth_w + 1e-9 && u_lo < id.mouth_w - 1e-9;  // columns through the corners stay
}

/// Neutral position P0(u, v) (3).
Eigen::Vector3d neutral_point(const Identity& id, double u, double v);

/// Displacement D_e(u, v) (3) of the expression from the neutral, in the neutral's frame;
/// p0 = neutral_point(id, u, v) (the jaw turns it).
Eigen::Vector3d displacement(const Identity& id, Expression e, double u, double v,
                             const Eigen::Vector3d& p0);

/// P0 + D_e.
inline Eigen::Vector3d surface_point(const Identity& id, Expression e, double u, double v) {
  const Eigen::Vector3d p0 = neutral_point(id, u, v);
  return p0 + displacement(id, e, u, v, p0);
}

/// Skin colour at a material point (3, linear RGB in [0, 1]): skin tone, lips, brows,
/// eyes, hair, blotches. The eyeball's iris and pupil do not move with the skin: where
/// given, eye_at (x, y of the point in the neutral's frame) places them.
Eigen::Vector3d albedo(const Identity& id, double u, double v, const Eigen::Vector2d* eye_at = nullptr);

/// True for material points whose colour can depend on the expression (the eyeballs).
bool in_eye_region(const Identity& id, double u, double v);

/// A triangulated grid over the material domain, clipped to the skin and cut open
/// along the mouth line. Vertex order is row-major (top row first), so two meshes of
/// one identity and step have the same vertices and faces.
struct MaterialMesh {
  Eigen::MatrixXd UV;  // #V by 2 material coordinates (u, v) in mm
  Eigen::MatrixXi F;   // #F by 3 vertex ids, counter-clockwise seen from +z
};
MaterialMesh material_mesh(const Identity& id, double step);

/// Positions of material points UV (#V by 2) on an expression (#V by 3). P0, when given,
/// holds their neutral positions (#V by 3) and saves evaluating them again.
Eigen::MatrixXd evaluate(const Identity& id, Expression e, const Eigen::MatrixXd& UV,
                         const Eigen::MatrixXd* P0 = nullptr);

/// The 68 iBUG points as material points (68 by 2, row k = iBUG number k + 1). The jaw
/// line (1..17) runs where the neutral still faces a frontal scanner.
Eigen::Matrix<double, 68, 2> ibug68_material(const Identity& id);

/// Centre of the head (3), about which the seeded rigid motions turn.
Eigen::Vector3d head_centre(const Identity& id);

}  // namespace facerig::sample
