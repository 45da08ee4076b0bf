#include "sample/face_model.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "sample/parallel.h"
#include "sample/random.h"

namespace facerig::sample {

namespace {

constexpr double kPi = 3.14159265358979323846;

double sq(double x) { return x * x; }
double clamp01(double x) { return std::clamp(x, 0.0, 1.0); }
double smoothstep(double e0, double e1, double x) {
  const double t = clamp01((x - e0) / (e1 - e0));
  return t * t * (3 - 2 * t);
}
// Separable Gaussian bump of unit height at (cx, cy).
double bump(double x, double y, double cx, double cy, double sx, double sy) {
  return std::exp(-sq((x - cx) / sx) - sq((y - cy) / sy));
}
// |x| rounded off within ~1.5 mm of 0: features mirrored by |u| then meet the midline
// without a crease (|x| - 1.1 / |x| away from it).
double smooth_abs(double x) { return x * x / std::sqrt(x * x + 2.25); }

// Cubic Hermite interpolation through (x_k, y_k), x ascending, with Catmull-Rom
// tangents and flat ends; constant beyond them. Used for the nose profile.
template <std::size_t N>
double hermite(const std::array<double, N>& x, const std::array<double, N>& y, double t) {
  if (t <= x.front()) return y.front();
  if (t >= x.back()) return y.back();
  std::size_t k = 0;
  while (k + 2 < N && t > x[k + 1]) ++k;
  auto slope = [&](std::size_t i) {
    if (i == 0 || i + 1 == N) return 0.0;  // flat ends: the profile blends into its surroundings
    return (y[i + 1] - y[i - 1]) / (x[i + 1] - x[i - 1]);
  };
  const double h = x[k + 1] - x[k], s = (t - x[k]) / h;
  const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s,
               h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
  return h00 * y[k] + h10 * h * slope(k) + h01 * y[k + 1] + h11 * h * slope(k + 1);
}

// Value noise on a unit lattice, smooth (quintic fade), values in [0, 1].
double value_noise(std::uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  auto fade = [](double t) { return t * t * t * (t * (t * 6 - 15) + 10); };
  auto at = [&](std::int64_t i, std::int64_t j) {
    return unit_of(hash_of(seed, static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(j)));
  };
  const double a = at(ix, iy), b = at(ix + 1, iy), c = at(ix, iy + 1), d = at(ix + 1, iy + 1);
  const double sx = fade(tx), sy = fade(ty);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}
// Noise in [-1, 1] with feature size `scale` mm.
double noise(std::uint64_t seed, double u, double v, double scale) {
  return 2 * value_noise(seed, u / scale + 37.1, v / scale - 11.7) - 1;
}

// ---- Feature curves shared by geometry, texture and landmarks ------------------------

// Half width of the head base at height v.
double half_width(const Identity& id, double v) {
  return id.A0 * (1 - id.taper_top * sq(std::max(0.0, (v - 10) / 100))) *
         (1 - id.taper_bottom * sq(std::max(0.0, -v / 90)));
}
// Jaw line: the lowest skin point at abscissa u.
double jaw_line(const Identity& id, double u) {
  return id.chin_y + (id.jaw_y - id.chin_y) * std::pow(std::abs(u) / id.jaw_x, id.jaw_k);
}
// How far (0..1) a point is into the chin's curl towards the jaw line.
double curl_t(const Identity& id, double u, double v) {
  return (jaw_line(id, u) + id.curl_l - v) / id.curl_l;
}

struct EyeLine {
  double tt;      // -1 at the inner corner, +1 at the outer corner
  double centre;  // y of the corner-to-corner line
  double upper;   // y of the upper lid margin
  double lower;   // y of the lower lid margin
};
// Eye fissure at abscissa u (either eye, by |u|).
EyeLine eye_line(const Identity& id, double u) {
  EyeLine e;
  e.tt = (std::abs(u) - id.eye_x) / id.eye_half;
  e.centre = id.eye_y + 0.5 * id.eye_tilt * e.tt;
  const double open = std::max(0.0, 1 - e.tt * e.tt);
  e.upper = e.centre + id.eye_up * std::pow(open, 0.75) * (1 - 0.15 * e.tt);
  e.lower = e.centre - id.eye_low * std::pow(open, 0.9) * (1 + 0.1 * e.tt);
  return e;
}
// Inside the eye fissure (1) or on the lids (0), with a soft margin `w` mm wide.
double fissure(const Identity& id, double u, double v, double w) {
  const EyeLine e = eye_line(id, u);
  if (std::abs(e.tt) >= 1) return 0;
  return smoothstep(0, 1, (e.upper - v) / w + 0.5) * smoothstep(0, 1, (v - e.lower) / w + 0.5);
}

// Brow centre line and half thickness at |u|.
double brow_line(const Identity& id, double au) {
  const double q = (au - id.brow_in_x) / (id.brow_out_x - id.brow_in_x);
  if (q < 0) return id.brow_in_y;
  const double mid = 0.5 * (id.brow_in_y + id.brow_out_y);
  if (q > 1) return id.brow_out_y - 6 * (q - 1);
  return id.brow_in_y + (id.brow_out_y - id.brow_in_y) * q + (id.brow_peak_y - mid) * 4 * q * (1 - q);
}
double brow_half_thickness(const Identity& id, double au) {
  const double q = clamp01((au - id.brow_in_x) / (id.brow_out_x - id.brow_in_x));
  return 4.6 - 2.6 * q;
}

// Lips: lateral weight (1 in the middle, 0 at and beyond the corners, C1 there).
double lip_weight(const Identity& id, double u) {
  const double t = u / id.mouth_w;
  return std::abs(t) < 1 ? sq(1 - t * t * t * t) : 0.0;
}
double upper_border(const Identity& id, double u) {
  const double t = u / id.mouth_w;
  if (std::abs(t) >= 1) return id.mouth_y;
  // Cupid's bow: a dip at the philtrum between two peaks.
  return id.mouth_y + id.lip_up_h * std::pow(1 - t * t, 0.6) * (1 - 0.14 * std::exp(-sq(u / 3.4)));
}
double lower_border(const Identity& id, double u) {
  const double t = u / id.mouth_w;
  if (std::abs(t) >= 1) return id.mouth_y;
  return id.mouth_y - id.lip_low_h * std::pow(1 - t * t, 0.55);
}
// Half the neutral gap between the inner lips at abscissa u.
double half_gap(const Identity& id, double u) {
  const double t = u / id.mouth_w;
  return std::abs(t) < 1 ? 0.5 * id.gap * std::pow(1 - t * t, 0.6) : 0.0;
}

// 1 on the lower lip / jaw side of the mouth line, 0 on the upper side. Across the
// mouth opening (|u| < mouth_w) it is a step, which the mesh never straddles (the cut);
// beyond the corners it turns into a smooth ramp that widens with the distance, so
// the cheeks stretch continuously when the jaw opens.
double lower_side(const Identity& id, double u, double v) {
  const double d = v - id.mouth_y;
  const double beyond = std::abs(u) - id.mouth_w;
  if (beyond < 0) return d < 0 ? 1.0 : 0.0;
  const double width = std::clamp(1.6 * beyond, 1e-3, 25.0);
  return smoothstep(0, 1, 0.5 - d / width);
}

// Nose profile at height v: protrusion of the ridge and its half width. The knots run
// from below the subnasale to above the nasion (ascending: tip - subnasale > 5 mm).
std::pair<double, double> nose_profile(const Identity& id, double v) {
  const double n = id.nasion_y, t = id.tip_y, s = id.subnasale_y, h = id.nose_h;
  const double w = id.nose_w / 9.5;
  const std::array<double, 9> x = {s - 5, s, 0.5 * (t + s) - 1, t - 3.5, t,
                                   n + 0.8 * (t - n), n + 0.45 * (t - n), n, n + 12};
  const std::array<double, 9> height = {0, 0.14 * h, 0.52 * h, 0.95 * h, h, 0.78 * h, 0.45 * h, 0.17 * h, 0};
  const std::array<double, 9> width = {6 * w, 6 * w, 7 * w, 9 * w, 8.4 * w, 6.0 * w, 5.3 * w, 6.0 * w, 8 * w};
  return {hermite(x, height, v), hermite(x, width, v)};
}

// Distance from p to the segment a-b (2D).
double segment_distance(double px, double py, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay;
  const double t = clamp01(((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy));
  return std::hypot(px - ax - t * dx, py - ay - t * dy);
}

// ---- The neutral height field ----------------------------------------------------------

double neutral_height(const Identity& id, double u, double v) {
  const double au = smooth_abs(u);
  // Base: lateral fall-off towards the sides, forehead recession, chin curl.
  const double s = std::min(std::abs(u) / half_width(id, v), 0.999);
  double z = -id.Dx * (1 - std::pow(1 - std::pow(s, id.px), 1 / id.px));
  const double tf = std::min(0.999, std::max(0.0, v - id.top_y0) / id.top_ry);
  z -= id.top_r * (1 - std::sqrt(1 - tf * tf));
  const double tc = std::clamp(curl_t(id, u, v), 0.0, 0.999);
  z -= id.curl_d * (1 - std::sqrt(1 - tc * tc));

  // Forehead: frontal eminences; temples hollow.
  z += 2.5 * bump(au, v, 24, 72, 16, 16);
  z -= 3.0 * bump(au, v, 60, 42, 9, 14);

  // Brow ridge along the brows, continuous over the glabella.
  {
    const double yb = brow_line(id, au);
    const double fall = std::exp(-sq(std::max(0.0, au - id.brow_out_x + 4) / 10));
    z += id.brow_ridge * (0.75 + 0.25 * smoothstep(0, 15, au)) * fall * std::exp(-sq((v - yb - 1) / 6.5));
  }

  // Eyes: socket, eyeball bulge, lid margins (the eyeball lies a little behind them), lid crease.
  {
    const double dx = au - id.eye_x, dy = v - id.eye_y;
    z -= id.socket_depth * bump(dx, dy, 0, 1.5, 17, 12);
    z += id.eye_bulge * bump(dx, dy, 0, 0, 10.5, 7.5);
    z -= 1.3 * fissure(id, u, v, 1.0);
    const EyeLine e = eye_line(id, u);
    const double lid = std::exp(-std::pow(std::abs(e.tt) / 1.1, 4));
    z -= 1.1 * lid * std::exp(-sq((v - e.upper - 4.5) / 1.5));
    z += 0.5 * lid * std::exp(-sq((v - e.lower + 2.0) / 1.8));  // lower lid fullness
  }

  // Cheeks and cheekbones; the hollow under them.
  z += id.cheek_h * bump(au, v, id.cheek_x, id.cheek_y, 16, 15);
  z += 3.0 * bump(au, v, 50, 17, 11, 7);
  z -= 2.5 * bump(au, v, 47, -28, 10, 11);

  // Muzzle: the mouth region stands forward of the cheeks.
  z += id.muzzle_h * bump(u, v, 0, id.mouth_y - 2, 30, 24);

  // Nose: ridge along the profile, alae with their groove, nostrils.
  {
    const auto [h, w] = nose_profile(id, v);
    z += h * std::exp(-std::pow(au / w, 2.2));
    z += id.ala_h * bump(au, v, id.ala_x, id.ala_y, id.ala_r, id.ala_r * 1.05);
    const double r = std::hypot(au - id.ala_x, v - id.ala_y);
    z -= 2.0 * smoothstep(id.ala_x - 3, id.ala_x + 2, au) * std::exp(-sq((r - id.ala_r * 1.35) / 1.4));
    z -= 3.2 * bump(au, v, 0.5 * id.ala_x + 1, id.subnasale_y + 2.2, 2.8, 1.7);
  }

  // Nasolabial folds.
  z -= 0.9 * std::exp(-sq(segment_distance(au, v, id.ala_x + id.ala_r + 1.5, id.ala_y + 1,
                                           id.mouth_w + 4, id.mouth_y - 1) / 3.5));

  // Philtrum: a groove between two columns from the lip to the nose.
  {
    const double window = smoothstep(upper_border(id, 0), upper_border(id, 0) + 2, v) *
                          (1 - smoothstep(id.subnasale_y - 3, id.subnasale_y, v));
    z += window * (0.4 * bump(au, v, 4.5, v, 2.4, 1) - 0.45 * std::exp(-sq(u / 2.8)));
  }

  // Lips: vermilion volumes, the white roll at the border, the roll into the mouth
  // at the mouth line, the dimple at the corners.
  {
    const double wl = lip_weight(id, u);
    if (wl > 0) {
      if (v >= id.mouth_y) {
        const double ub = upper_border(id, u);
        const double sl = (v - id.mouth_y) / std::max(0.5, ub - id.mouth_y);
        z += id.lip_up_full * wl * std::exp(-sq((sl - 0.45) / 0.5));
        z += 0.5 * wl * std::exp(-sq((v - ub) / 0.8));
      } else {
        const double lb = lower_border(id, u);
        const double sl = (id.mouth_y - v) / std::max(0.5, id.mouth_y - lb);
        z += id.lip_low_full * wl * std::exp(-sq((sl - 0.5) / 0.55));
      }
      z -= 2.2 * wl * std::exp(-sq((v - id.mouth_y) / 2.0));
    }
    z -= 1.5 * bump(au, v, id.mouth_w, id.mouth_y, 3, 3);
  }

  // Mentolabial groove and the chin.
  z -= 2.5 * bump(u, v, 0, id.mouth_y - id.lip_low_h - 6, 14, 4.5);
  z += id.chin_h * bump(u, v, 0, id.chin_y + 15, 16, 10);
  return z;
}

// ---- Expressions ------------------------------------------------------------------------

struct Regions {
  double lower;        // lower side of the mouth line (1) or upper (0)
  double brow, brow_in, brow_out;
  double lid_up, lid_low;
  double corner_r, corner_l;  // around each mouth corner
  double cheek;
  double lip_up, lip_low;     // the lips on either side of the mouth line
  double chin;
};

Regions regions(const Identity& id, double u, double v) {
  Regions r;
  const double au = smooth_abs(u);
  r.lower = lower_side(id, u, v);
  r.brow = bump(au, v, 32, id.brow_peak_y - 2, 20, 9);
  r.brow_in = bump(au, v, id.brow_in_x + 3, id.brow_in_y, 9, 8);
  r.brow_out = bump(au, v, id.brow_out_x - 4, id.brow_out_y, 9, 8);
  const EyeLine e = eye_line(id, u);
  const double lateral = std::exp(-std::pow(std::abs(e.tt) / 1.05, 4));
  const double du = v - e.upper, dl = v - e.lower;
  r.lid_up = lateral * (du > 0 ? std::exp(-sq(du / 7)) : std::exp(-sq(du / 2.2)));
  r.lid_low = lateral * (dl < 0 ? std::exp(-sq(dl / 5)) : std::exp(-sq(dl / 2.0)));
  r.corner_r = bump(u, v, -id.mouth_w, id.mouth_y, 11, 9);
  r.corner_l = bump(u, v, id.mouth_w, id.mouth_y, 11, 9);
  r.cheek = bump(au, v, 36, -6, 14, 13);
  const double lips_lateral = std::exp(-sq(u / (id.mouth_w + 6)));
  r.lip_up = (1 - r.lower) * lips_lateral * std::exp(-sq((v - id.mouth_y) / 9));
  r.lip_low = r.lower * lips_lateral * std::exp(-sq((v - id.mouth_y + 0.5 * id.lip_low_h) / 8));
  r.chin = bump(u, v, 0, id.chin_y + 16, 18, 12);
  return r;
}

// Displacement of the lower face when the jaw turns by `degrees` about the joint axis.
// Its weight: the lower side of the mouth line, fading out towards the ears.
Eigen::Vector3d jaw_open(const Identity& id, double u, const Eigen::Vector3d& p, double lower,
                         double degrees) {
  const double w = lower * (1 - smoothstep(45, 75, std::abs(u)));
  if (w == 0 || degrees == 0) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d pivot(0, id.eye_y - 8, -78);
  const Eigen::AngleAxisd R(degrees * kPi / 180, Eigen::Vector3d::UnitX());
  const Eigen::Vector3d r = p - pivot;
  return w * (R * r - r);
}

}  // namespace

std::string_view expression_name(Expression e) {
  switch (e) {
    case Expression::neutral: return "neutral";
    case Expression::joy: return "joy";
    case Expression::sadness: return "sadness";
    case Expression::fear: return "fear";
    case Expression::anger: return "anger";
    case Expression::surprise: return "surprise";
    case Expression::disgust: return "disgust";
  }
  return "neutral";
}

Identity make_identity(unsigned seed) {
  Identity id;
  id.seed = seed;
  Rng rng(hash_of(0x1D3A7F5Bu, seed));
  // Overall size first, then every feature on its own (+-10 % sizes, smaller for places).
  const double sc = rng.jitter(1.0, 0.05);
  auto size = [&](double& x, double rel = 0.10) { x = rng.jitter(x * sc, rel); };
  auto place = [&](double& x, double rel = 0.04) { x = rng.jitter(x * sc, rel); };
  size(id.A0, 0.06);
  size(id.Dx);
  id.px = rng.jitter(id.px, 0.06);
  size(id.top_r);
  place(id.chin_y, 0.03);
  size(id.jaw_x, 0.06);
  place(id.jaw_y, 0.06);
  id.jaw_k = rng.jitter(id.jaw_k, 0.1);
  size(id.curl_l);
  size(id.curl_d);
  size(id.eye_x, 0.05);
  place(id.eye_y, 0.06);
  size(id.eye_half, 0.07);
  size(id.eye_up);
  size(id.eye_low);
  id.eye_tilt = rng.uniform(0.0, 2.5);
  size(id.socket_depth);
  size(id.eye_bulge);
  place(id.brow_in_y, 0.04);
  place(id.brow_peak_y, 0.04);
  place(id.brow_out_y, 0.04);
  size(id.brow_in_x, 0.08);
  size(id.brow_out_x, 0.05);
  size(id.brow_ridge, 0.2);
  place(id.nasion_y, 0.05);
  id.tip_y = rng.uniform(-4.0, 1.0) * sc;
  place(id.subnasale_y, 0.06);
  size(id.nose_h);
  size(id.nose_w);
  size(id.ala_x, 0.08);
  place(id.ala_y, 0.08);
  size(id.ala_r, 0.08);
  size(id.ala_h);
  place(id.mouth_y, 0.04);
  size(id.mouth_w, 0.08);
  size(id.lip_up_h);
  size(id.lip_low_h);
  size(id.lip_up_full, 0.15);
  size(id.lip_low_full, 0.15);
  id.gap = rng.uniform(1.8, 2.6);
  size(id.chin_h, 0.15);
  size(id.cheek_h, 0.15);
  size(id.cheek_x, 0.05);
  size(id.muzzle_h);
  place(id.hairline_y, 0.05);
  // Keep the features in their order whatever the jitter did.
  id.brow_peak_y = std::max(id.brow_peak_y, std::max(id.brow_in_y, id.brow_out_y) + 1.5);
  id.brow_in_y = std::max(id.brow_in_y, id.eye_y + 8);
  id.brow_out_y = std::max(id.brow_out_y, id.eye_y + 8);
  id.nasion_y = std::clamp(id.nasion_y, id.eye_y + 2, id.brow_in_y - 2);

  // Colours: a skin tone between light and dark, lips and hair to match, an iris colour.
  const double tone = rng.uniform();
  // Linear RGB (the image applies gamma 2.2): light to dark skin.
  const Eigen::Vector3d light(0.80, 0.50, 0.36), dark(0.17, 0.075, 0.045);
  id.skin = light + (dark - light) * tone;
  id.skin.x() *= rng.jitter(1.0, 0.03);
  id.skin.z() *= rng.jitter(1.0, 0.06);
  id.lip = id.skin.cwiseProduct(Eigen::Vector3d(0.85, 0.52, 0.55));
  const double hair_dark = std::max(rng.uniform(), tone);
  const Eigen::Vector3d blond(0.36, 0.22, 0.08), black(0.018, 0.014, 0.011);
  id.hair = blond + (black - blond) * hair_dark;
  id.brow_hair = id.hair * 0.8;
  const Eigen::Vector3d irises[4] = {{0.10, 0.04, 0.012}, {0.07, 0.15, 0.27}, {0.08, 0.14, 0.05},
                                     {0.18, 0.10, 0.03}};
  id.iris = irises[std::min(3, int(rng.uniform() * 4))];
  return id;
}

bool inside_material(const Identity& id, double u, double v) {
  if (u < kUMin || u > kUMax || v < kVMin || v > kVMax) return false;
  if (std::abs(u) >= 0.965 * half_width(id, v)) return false;
  if (v > kVMax - 22 * sq(u / 70)) return false;  // the scan's top edge, rounded
  if (curl_t(id, u, v) >= 0.955) return false;
  return true;
}

Eigen::Vector3d neutral_point(const Identity& id, double u, double v) {
  double y = v;
  // The parted lips: the two sides of the mouth opening are pushed apart.
  if (std::abs(u) < id.mouth_w) {
    const double g = half_gap(id, u) * std::exp(-sq((v - id.mouth_y) / 3.5));
    y += v >= id.mouth_y ? g : -g;
  }
  return {u, y, neutral_height(id, u, v)};
}

Eigen::Vector3d displacement(const Identity& id, Expression e, double u, double v,
                             const Eigen::Vector3d& p) {
  if (e == Expression::neutral) return Eigen::Vector3d::Zero();
  const Regions r = regions(id, u, v);
  const double su = std::tanh(u / 5);  // odd and smooth: x moves meet at the midline without a tear
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  auto corners = [&](double x_out, double y, double z) {
    d += r.corner_r * Eigen::Vector3d(-x_out, y, z) + r.corner_l * Eigen::Vector3d(x_out, y, z);
  };
  switch (e) {
    case Expression::joy:
      corners(5.0, 7.5, -3.5);
      d += r.cheek * Eigen::Vector3d(0, 4.0, 3.0);
      d += r.lid_low * Eigen::Vector3d(0, 1.6, 0.4);
      d += r.lid_up * Eigen::Vector3d(0, -0.6, 0);
      d += r.lip_up * Eigen::Vector3d(0, 0.6, -0.5);
      d += jaw_open(id, u, p, r.lower, 1.0);
      break;
    case Expression::sadness:
      d += r.brow_in * Eigen::Vector3d(-su * 1.5, 6.0, 0.3);
      d += r.brow_out * Eigen::Vector3d(0, -2.0, 0);
      d += r.lid_up * Eigen::Vector3d(0, -1.2, 0);
      corners(-0.5, -5.5, -1.0);
      d += r.lip_low * Eigen::Vector3d(0, 1.2, 1.8);
      d += r.chin * Eigen::Vector3d(0, 1.5, 1.0);
      break;
    case Expression::fear:
      d += r.brow * Eigen::Vector3d(-su * 2.5, 6.0, 0.5);
      d += r.brow_in * Eigen::Vector3d(0, 2.0, 0);
      d += r.lid_up * Eigen::Vector3d(0, 3.2, 0.6);
      d += r.lid_low * Eigen::Vector3d(0, -1.0, 0);
      corners(4.0, -2.5, -2.0);
      d += r.lip_up * Eigen::Vector3d(0, 0, -1.0);
      d += r.lip_low * Eigen::Vector3d(0, -1.0, -1.0);
      d += jaw_open(id, u, p, r.lower, 3.5);
      break;
    case Expression::anger:
      d += r.brow * Eigen::Vector3d(-su * 4.0, -5.5, 1.0);
      d += r.brow_in * Eigen::Vector3d(0, -2.0, 0.5);
      d += bump(u, v, 0, id.brow_in_y, 9, 7) * Eigen::Vector3d(0, -1.0, 1.5);
      d += r.lid_up * Eigen::Vector3d(0, 0.8, 0);
      d += r.lid_low * Eigen::Vector3d(0, 1.5, 0.3);
      d += r.lip_up * Eigen::Vector3d(0, -1.3, -0.8);
      d += r.lip_low * Eigen::Vector3d(0, 1.3, -0.5);
      corners(-1.5, 0, -0.5);
      d += bump(std::abs(u), v, id.ala_x, id.ala_y, 7, 6) * Eigen::Vector3d(su * 1.5, 0.5, 0.3);
      d += r.chin * Eigen::Vector3d(0, 2.0, 0.8);
      break;
    case Expression::surprise: {
      const double lift = std::exp(-sq((smooth_abs(u) - 28) / 28)) *
                          (v < id.brow_peak_y - 3 ? std::exp(-sq((v - id.brow_peak_y + 3) / 9))
                                                  : std::exp(-sq((v - id.brow_peak_y + 3) / 35)));
      d += lift * Eigen::Vector3d(0, 10.0, 0.5);
      d += r.lid_up * Eigen::Vector3d(0, 4.0, 0.8);
      d += r.lid_low * Eigen::Vector3d(0, -1.5, 0);
      corners(-2.5, -1.0, 0);
      d += r.lip_up * Eigen::Vector3d(0, 1.0, 0);
      d += jaw_open(id, u, p, r.lower, 7.0);
      break;
    }
    case Expression::disgust: {
      d += r.brow * Eigen::Vector3d(-su * 2.0, -3.0, 0.5);
      const double dorsum = bump(u, v, 0, id.nasion_y - 10, 9, 9);
      d += dorsum * Eigen::Vector3d(0, 1.8, 0.6 + 0.5 * std::sin(v * 2 * kPi / 3.5));
      d += bump(std::abs(u), v, id.ala_x, id.ala_y, 7, 6) * Eigen::Vector3d(su * 0.8, 2.0, 0.6);
      const double lift = (1 - r.lower) * std::exp(-sq(u / (id.mouth_w + 2))) *
                          std::exp(-sq((v - id.mouth_y - 5) / 10));
      d += lift * Eigen::Vector3d(0, 3.8, 1.2);
      d += r.lip_low * Eigen::Vector3d(0, -2.2, 1.5);
      corners(0, -3.0, -1.0);
      d += r.cheek * Eigen::Vector3d(0, 2.5, 1.5);
      d += r.lid_low * Eigen::Vector3d(0, 1.5, 0.4);
      d += jaw_open(id, u, p, r.lower, 1.5);
      break;
    }
    case Expression::neutral: break;
  }
  return d;
}

Eigen::Vector3d albedo(const Identity& id, double u, double v, const Eigen::Vector2d* eye_at) {
  const double au = std::abs(u);
  const std::uint64_t s = hash_of(0xA1BEDu, id.seed);
  // Skin with blotches at three scales, blush on the cheeks, shade in the sockets.
  double lum = 1 + 0.05 * noise(s, u, v, 14) + 0.025 * noise(s + 1, u, v, 4) +
               0.02 * noise(s + 2, u, v, 1.1);
  lum *= 1 - 0.07 * bump(au, v, id.eye_x, id.eye_y - 3, 14, 8);
  Eigen::Vector3d c = id.skin * lum;
  const double blush = bump(au, v, id.cheek_x - 4, id.cheek_y - 4, 15, 13);
  c = c.cwiseProduct(Eigen::Vector3d::Ones() + blush * Eigen::Vector3d(0.08, -0.06, -0.05));
  c -= 0.04 * bump(au, v, id.ala_x, id.ala_y, id.ala_r, id.ala_r) * Eigen::Vector3d(-0.5, 0.5, 0.5);

  // Lips: vermilion between the borders, soft at the edges.
  const double wl = lip_weight(id, u);
  if (std::abs(u) < id.mouth_w) {
    const double edge = 0.6;
    const double in_up = smoothstep(-edge, edge, upper_border(id, u) - v) * (v >= id.mouth_y ? 1 : 0);
    const double in_low = smoothstep(-edge, edge, v - lower_border(id, u)) * (v < id.mouth_y ? 1 : 0);
    const double m = std::min(1.0, (in_up + in_low) * std::min(1.0, 3 * std::cbrt(wl)));
    const Eigen::Vector3d lipc = id.lip * (1 + 0.05 * noise(s + 3, u * 3, v * 0.7, 1.0));
    c = c + (lipc - c) * m;
    // The inside of the lips, where they roll into the mouth, is darker and redder.
    const double inner = wl * std::exp(-sq((v - id.mouth_y) / 1.2));
    c = c.cwiseProduct(Eigen::Vector3d(1 - 0.25 * inner, 1 - 0.4 * inner, 1 - 0.35 * inner));
  }
  c *= 1 - 0.2 * bump(au, v, id.mouth_w, id.mouth_y, 1.8, 1.5);

  // Nostrils.
  c *= 1 - 0.75 * bump(au, v, 0.5 * id.ala_x + 1, id.subnasale_y + 2.2, 2.3, 1.3);

  // Brows: a band of hair strands along the brow line.
  {
    const double yb = brow_line(id, au), half = brow_half_thickness(id, au);
    const double along = smoothstep(id.brow_in_x - 4, id.brow_in_x + 1, au) *
                         (1 - smoothstep(id.brow_out_x - 2, id.brow_out_x + 3, au));
    const double band = along * smoothstep(-1.2, 0.6, half - std::abs(v - yb));
    const double strands = 0.5 + 0.5 * noise(s + 4, u * 0.5 + v * 0.3, v, 0.45);
    const double m = band * (0.45 + 0.55 * strands);
    c = c + (id.brow_hair - c) * m;
  }

  // Scalp hair above the hairline (lower at the temples).
  {
    const double hl = id.hairline_y - 16 * sq(std::min(1.0, au / 62)) + 2 * noise(s + 5, u, 0, 6);
    const double m = smoothstep(hl - 1.5, hl + 2.0, v);
    if (m > 0) {
      const Eigen::Vector3d hc = id.hair * (0.8 + 0.35 * noise(s + 6, u * 0.35, v, 0.5));
      c = c + (hc - c) * m;
    }
  }

  // Eyes: sclera, iris, pupil in the fissure; the lash line along the upper margin.
  {
    const EyeLine e = eye_line(id, u);
    if (std::abs(e.tt) < 1.1) {
      const double lash = std::exp(-sq((v - e.upper - 0.45) / 0.5)) * std::exp(-std::pow(std::abs(e.tt), 6));
      c = c + (Eigen::Vector3d(0.012, 0.009, 0.008) - c) * (0.85 * lash);
      const double m = fissure(id, u, v, 0.35);
      if (m > 0) {
        // The eyeball does not stretch with the lids: iris and pupil are placed by where
        // the point is (eye_at), the fissure by which skin it is.
        const double ex = eye_at ? eye_at->x() : u, ey = eye_at ? eye_at->y() : v;
        const double ix = std::abs(ex) - id.eye_x + 0.3, iy = ey - (id.eye_y + 0.35 * (id.eye_up - id.eye_low));
        const double r = std::hypot(ix, iy);
        const double ri = 5.7, rp = 2.2;
        Eigen::Vector3d sclera(0.76, 0.70, 0.66);
        sclera *= 1 - 0.12 * std::pow(std::abs(e.tt), 3);  // shaded towards the corners
        Eigen::Vector3d eye = sclera;
        if (r < ri + 0.4) {
          const double ang = std::atan2(iy, ix);
          Eigen::Vector3d iris = id.iris * (0.75 + 0.35 * noise(s + 7, ang * 8, r, 0.7));
          iris *= 1 - 0.5 * smoothstep(ri - 1.0, ri, r);  // limbal ring
          const double t_iris = smoothstep(ri + 0.4, ri - 0.2, r);
          eye = sclera + (iris - sclera) * t_iris;
          eye = eye + (Eigen::Vector3d(0.004, 0.004, 0.004) - eye) * smoothstep(rp + 0.3, rp - 0.3, r);
        }
        c = c + (eye - c) * m;
      }
    }
  }
  return c.cwiseMax(0.0).cwiseMin(1.0);
}

bool in_eye_region(const Identity& id, double u, double v) {
  const EyeLine e = eye_line(id, u);
  return std::abs(e.tt) < 1.1 && std::abs(v - id.eye_y) < id.eye_up + id.eye_low + 4;
}

MaterialMesh material_mesh(const Identity& id, double step) {
  // Columns symmetric about u = 0 and through the mouth corners (the spacing is adjusted a
  // little for that); rows kLipEdge above and below the mouth line and then every `step`,
  // so the cut runs between two rows and ends exactly at the corners.
  const double du = id.mouth_w / std::max(1.0, std::round(id.mouth_w / step));
  const int half_u = static_cast<int>(std::floor(kUMax / du));
  const int nu = 2 * half_u + 1;
  const double edge = std::min(kLipEdge, 0.5 * step);
  const int n_above = static_cast<int>(std::floor((kVMax - id.mouth_y - edge) / step)) + 1;
  const int n_below = static_cast<int>(std::floor((id.mouth_y - edge - kVMin) / step)) + 1;
  const int nv = n_above + n_below;
  auto u_of = [&](int i) { return (i - half_u) * du; };
  auto v_of = [&](int row) {  // row 0 at the top
    return row < n_above ? id.mouth_y + edge + (n_above - 1 - row) * step
                         : id.mouth_y - edge - (row - n_above) * step;
  };

  std::vector<char> inside(std::size_t(nu) * nv);
  for (int row = 0; row < nv; ++row)
    for (int i = 0; i < nu; ++i) inside[std::size_t(row) * nu + i] = inside_material(id, u_of(i), v_of(row));
  auto in = [&](int i, int row) { return inside[std::size_t(row) * nu + i] != 0; };

  std::vector<std::array<int, 6>> cells;  // grid ids of two triangles
  std::vector<int> id_of(std::size_t(nu) * nv, -1);
  auto gid = [&](int i, int row) { return row * nu + i; };
  for (int row = 0; row + 1 < nv; ++row) {
    const double v_hi = v_of(row), v_lo = v_of(row + 1);
    const bool straddles = v_lo < id.mouth_y && v_hi > id.mouth_y;
    for (int i = 0; i + 1 < nu; ++i) {
      if (!in(i, row) || !in(i + 1, row) || !in(i, row + 1) || !in(i + 1, row + 1)) continue;
      if (straddles && in_mouth_cut(id, u_of(i), u_of(i + 1))) continue;
      const int a = gid(i, row), b = gid(i + 1, row), c = gid(i, row + 1), d = gid(i + 1, row + 1);
      // Mirror-symmetric diagonals, so the left and right halves are triangulated alike.
      if (u_of(i) + 0.5 * step < 0)
        cells.push_back({a, c, d, a, d, b});
      else
        cells.push_back({a, c, b, b, c, d});
      for (int k : {a, b, c, d}) id_of[k] = 0;
    }
  }
  MaterialMesh m;
  int count = 0;
  for (auto& x : id_of)
    if (x == 0) x = count++;
  m.UV.resize(count, 2);
  for (int row = 0; row < nv; ++row)
    for (int i = 0; i < nu; ++i)
      if (const int k = id_of[gid(i, row)]; k >= 0) m.UV.row(k) << u_of(i), v_of(row);
  m.F.resize(Eigen::Index(cells.size()) * 2, 3);
  for (std::size_t c = 0; c < cells.size(); ++c)
    for (int t = 0; t < 2; ++t)
      for (int k = 0; k < 3; ++k) m.F(Eigen::Index(2 * c + t), k) = id_of[cells[c][3 * t + k]];
  return m;
}

Eigen::MatrixXd evaluate(const Identity& id, Expression e, const Eigen::MatrixXd& UV,
                         const Eigen::MatrixXd* P0) {
  Eigen::MatrixXd V(UV.rows(), 3);
  parallel_for(UV.rows(), [&](std::ptrdiff_t i) {
    const double u = UV(i, 0), v = UV(i, 1);
    const Eigen::Vector3d p0 = P0 ? Eigen::Vector3d(P0->row(i).transpose()) : neutral_point(id, u, v);
    V.row(i) = (p0 + displacement(id, e, u, v, p0)).transpose();
  });
  return V;
}

Eigen::Vector3d head_centre(const Identity& id) { return {0, id.eye_y - 20, -85}; }

Eigen::Matrix<double, 68, 2> ibug68_material(const Identity& id) {
  Eigen::Matrix<double, 68, 2> M;
  auto set = [&](int n, double u, double v) { M.row(n - 1) << u, v; };

  // Jaw line 1..17: where the neutral surface still faces a frontal scanner (normal
  // within ~72 degrees of +z) and at least 2.5 mm inside the skin, found by marching out
  // from the face centre; then equal 3D arc lengths from ear level to ear level.
  auto facing = [&](double u, double v) {
    const double h = 0.25;
    const Eigen::Vector3d pu = neutral_point(id, u + h, v) - neutral_point(id, u - h, v);
    const Eigen::Vector3d pv = neutral_point(id, u, v + h) - neutral_point(id, u, v - h);
    return pu.cross(pv).normalized().z();
  };
  const double cu = 0, cv = 0;
  auto good = [&](double u, double v, double du, double dv) {
    return inside_material(id, u, v) && inside_material(id, u + 2.5 * du, v + 2.5 * dv) &&
           facing(u, v) >= 0.3;
  };
  std::vector<Eigen::Vector2d> outline;
  for (double deg = 150; deg <= 390.0001; deg += 1.0) {
    const double a = deg * kPi / 180, du = std::cos(a), dv = std::sin(a);
    // Out in 1 mm steps to the first failing point, then bisect to 0.01 mm.
    double lo = 40, hi = 40;
    while (hi < 160 && good(cu + hi * du, cv + hi * dv, du, dv)) lo = hi, hi += 1;
    for (int it = 0; it < 7; ++it) {
      const double mid = 0.5 * (lo + hi);
      (good(cu + mid * du, cv + mid * dv, du, dv) ? lo : hi) = mid;
    }
    outline.emplace_back(cu + lo * du, cv + lo * dv);
  }
  // Ends at ear level: just below the outer eye corners.
  const double ear_v = id.eye_y - 4;
  auto cross_at = [&](std::size_t k) {  // point between outline[k] and outline[k+1] at v = ear_v
    const Eigen::Vector2d a = outline[k], b = outline[k + 1];
    const double t = (ear_v - a.y()) / (b.y() - a.y());
    return Eigen::Vector2d(a + t * (b - a));
  };
  std::size_t first = 0, last = outline.size() - 2;
  while (first + 1 < outline.size() && !(outline[first].y() >= ear_v && outline[first + 1].y() < ear_v)) ++first;
  while (last > first && !(outline[last].y() < ear_v && outline[last + 1].y() >= ear_v)) --last;
  std::vector<Eigen::Vector2d> path;
  path.push_back(cross_at(first));
  for (std::size_t k = first + 1; k <= last; ++k) path.push_back(outline[k]);
  path.push_back(cross_at(last));
  std::vector<double> arc(path.size(), 0.0);
  for (std::size_t k = 1; k < path.size(); ++k)
    arc[k] = arc[k - 1] + (neutral_point(id, path[k].x(), path[k].y()) -
                           neutral_point(id, path[k - 1].x(), path[k - 1].y()))
                              .norm();
  for (int n = 1; n <= 17; ++n) {
    const double target = arc.back() * (n - 1) / 16.0;
    std::size_t k = 1;
    while (k + 1 < path.size() && arc[k] < target) ++k;
    const double t = (target - arc[k - 1]) / std::max(1e-12, arc[k] - arc[k - 1]);
    const Eigen::Vector2d p = path[k - 1] + t * (path[k] - path[k - 1]);
    set(n, p.x(), p.y());
  }
  // The chin on the midline exactly (the outline is symmetric up to the march's steps).
  M(8, 0) = 0;

  // Brows 18..22 (right, outer to inner) and 23..27 (left, inner to outer), on the
  // upper half of the hair band.
  for (int k = 0; k < 5; ++k) {
    const double q = 1 - k / 4.0;  // 18 is the outer end
    const double au = id.brow_in_x + 1 + q * (id.brow_out_x - id.brow_in_x - 3);
    const double v = brow_line(id, au) + 0.35 * brow_half_thickness(id, au);
    set(18 + k, -au, v);
    set(27 - k, au, v);
  }
  // Nose: bridge 28..31 down to the tip, base 32..36 from right to left.
  const double tip_v = id.tip_y;
  for (int k = 0; k < 4; ++k) set(28 + k, 0, id.nasion_y + (tip_v - id.nasion_y) * k / 3.0);
  set(34, 0, id.subnasale_y);
  set(33, -0.45 * id.ala_x, id.subnasale_y + 1.5);
  set(35, 0.45 * id.ala_x, id.subnasale_y + 1.5);
  set(32, -0.9 * id.ala_x, id.subnasale_y + 3.0);
  set(36, 0.9 * id.ala_x, id.subnasale_y + 3.0);
  // Eyes: corners where the lid margins meet, lid points at a third and two thirds.
  for (int side : {-1, 1}) {
    auto at = [&](double tt, bool upper) {
      const double au = id.eye_x + tt * id.eye_half;
      const EyeLine e = eye_line(id, au);
      return Eigen::Vector2d(side * au, std::abs(tt) >= 1 ? e.centre : (upper ? e.upper : e.lower));
    };
    // iBUG numbering: right eye 37 outer, 38 39 upper, 40 inner, 41 42 lower (inner to outer);
    // left eye 43 inner, 44 45 upper, 46 outer, 47 48 lower (outer to inner).
    const int base = side < 0 ? 37 : 43;
    const double t0 = side < 0 ? 1 : -1;  // first point's tt
    const Eigen::Vector2d p[6] = {at(t0, true), at(t0 / 3, true), at(-t0 / 3, true), at(-t0, true),
                                  at(-t0 / 3, false), at(t0 / 3, false)};
    for (int k = 0; k < 6; ++k) set(base + k, p[k].x(), p[k].y());
  }
  // Mouth: outer 49..60 from the right corner over the upper lip and back under the lower,
  // inner 61..68 likewise; the corners just beyond the end of the opening.
  const double w = id.mouth_w, my = id.mouth_y;
  const double uo[5] = {-w - 0.8, -0.62 * w, -0.27 * w, 0, 0.27 * w};
  set(49, uo[0], my);
  set(50, uo[1], upper_border(id, uo[1]));
  set(51, uo[2], upper_border(id, uo[2]));
  set(52, 0, upper_border(id, 0));
  set(53, 0.27 * w, upper_border(id, 0.27 * w));
  set(54, 0.62 * w, upper_border(id, 0.62 * w));
  set(55, w + 0.8, my);
  set(56, 0.62 * w, lower_border(id, 0.62 * w));
  set(57, 0.27 * w, lower_border(id, 0.27 * w));
  set(58, 0, lower_border(id, 0));
  set(59, -0.27 * w, lower_border(id, -0.27 * w));
  set(60, -0.62 * w, lower_border(id, -0.62 * w));
  const double e = kLipEdge;  // the inner lip lines, on the last rows of the material meshes
  set(61, -w - 0.3, my);
  set(62, -0.45 * w, my + e);
  set(63, 0, my + e);
  set(64, 0.45 * w, my + e);
  set(65, w + 0.3, my);
  set(66, 0.45 * w, my - e);
  set(67, 0, my - e);
  set(68, -0.45 * w, my - e);
  return M;
}

}  // namespace facerig::sample
