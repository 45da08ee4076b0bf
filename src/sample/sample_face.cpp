#include "sample/sample_face.h"

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>
#include <map>
#include <memory>
#include <string>

#include "core/error.h"
#include "core/files.h"
#include "geometry/mesh_query.h"
#include "io/obj.h"
#include "io/ply.h"
#include "landmarks/facerig48.h"
#include "landmarks/ibug68.h"
#include "sample/face_model.h"
#include "sample/parallel.h"
#include "sample/random.h"
#include "sample/scanner.h"

namespace facerig::sample {
namespace fs = std::filesystem;

namespace {

/// x_scan = R x_model + t (model frame: the neutral's).
struct Rigid {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d operator()(const Eigen::Vector3d& p) const { return R * p + t; }
  Eigen::MatrixXd apply(const Eigen::MatrixXd& V) const {  // V #V by 3
    return (V * R.transpose()).rowwise() + t.transpose();
  }
};

// A small head motion between captures: a turn of up to max_deg about a random axis
// through the head centre, then a shift of up to max_mm.
Rigid head_motion(Rng& rng, const Eigen::Vector3d& centre, double max_deg, double max_mm) {
  Eigen::Vector3d axis(rng.normal(), rng.normal(), rng.normal());
  if (axis.norm() < 1e-9) axis = Eigen::Vector3d::UnitY();
  const double angle = rng.uniform(0.3, 1.0) * max_deg * 3.14159265358979323846 / 180;
  Eigen::Vector3d shift(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  shift *= max_mm * rng.uniform(0.3, 1.0) / std::max(1.0, shift.norm());
  Rigid m;
  m.R = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  m.t = centre + shift - m.R * centre;
  return m;
}

// The iBUG-68 number each facerig-48 point is (landmarks-48.md), 0 for constructed ones.
constexpr std::array<int, landmarks::kCount> kGivenIbug = {
    1, 3, 5, 7, 9, 11, 13, 15, 17, 0, 0, 0, 0, 0,       // contour, temples, forehead
    61, 62, 63, 64, 65, 66, 67, 68,                      // inner lip loop
    18, 20, 22, 23, 25, 27,                              // brows
    37, 0, 40, 0, 43, 0, 46, 0,                          // eyes
    28, 31, 32, 34, 36, 51, 53, 57, 59, 0, 0, 0};        // nose, outer lips, cheeks, mentolabial

nlohmann::ordered_json point_json(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

nlohmann::ordered_json named_points(const Eigen::Matrix<double, landmarks::kCount, 3>& P) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (int i = 0; i < landmarks::kCount; ++i)
    j[std::string(landmarks::names()[i])] = point_json(P.row(i).transpose());
  return j;
}

// The inside of the mouth for the colour image: a strip joining the two inner lip edges
// of the fine material mesh (set back behind the lips when placed).
struct MouthStrip {
  std::vector<int> vertices;  // fine mesh vertex ids
  Eigen::MatrixXi F;          // #F by 3 ids into `vertices`
};

MouthStrip mouth_strip(const Identity& id, const MaterialMesh& fine, double step) {
  // The rows just above and below the mouth line, by column (u in micrometres).
  const double edge = std::min(kLipEdge, 0.5 * step);
  std::map<long, int> upper, lower;  // column -> local id
  MouthStrip m;
  for (Eigen::Index i = 0; i < fine.UV.rows(); ++i) {
    const double u = fine.UV(i, 0), dv = fine.UV(i, 1) - id.mouth_y;
    if (std::abs(u) > id.mouth_w + step) continue;
    const bool up = std::abs(dv - edge) < 1e-6, down = std::abs(dv + edge) < 1e-6;
    if (!up && !down) continue;
    (up ? upper : lower)[std::lround(u * 1000)] = int(m.vertices.size());
    m.vertices.push_back(int(i));
  }
  std::vector<std::array<int, 3>> tris;
  for (auto a = upper.begin(); a != upper.end() && std::next(a) != upper.end(); ++a) {
    const auto b = std::next(a);
    const auto c = lower.find(a->first), d = lower.find(b->first);
    if (c == lower.end() || d == lower.end()) continue;
    tris.push_back({a->second, c->second, b->second});
    tris.push_back({b->second, c->second, d->second});
  }
  m.F.resize(Eigen::Index(tris.size()), 3);
  for (std::size_t t = 0; t < tris.size(); ++t) m.F.row(Eigen::Index(t)) << tris[t][0], tris[t][1], tris[t][2];
  return m;
}

// Rounds to 1e-5 mm: the ground-truth OBJ then prints short numbers.
Eigen::MatrixXd rounded(const Eigen::MatrixXd& V) {
  return V.unaryExpr([](double x) { return std::round(x * 1e5) / 1e5; });
}

}  // namespace

std::vector<fs::path> write_sample_subject(const fs::path& dir, const SampleOptions& opt,
                                           const std::function<void(int done, int total)>& progress) {
  if (!(opt.material_step_mm >= 0.1 && opt.material_step_mm <= 2) || !(opt.gt_step_mm >= 0.3) ||
      !(opt.pixel_mm >= 0.2 && opt.pixel_mm <= 3) || opt.texture_supersample < 1 ||
      opt.texture_supersample > 4 || !(opt.noise_mm >= 0) || !(opt.landmark_noise_mm >= 0))
    throw Error("sample: option out of range");
  // A folder with subject.json is complete: drop an old one until the new files are all there.
  std::error_code ec;
  fs::remove(dir / "subject.json", ec);
  const Identity id = make_identity(opt.seed);
  const int total = int(kExpressions.size());
  std::vector<fs::path> written;

  // The surface the scanner sees (fine) and the one written as ground truth (coarser);
  // both are grids over the material domain, the same in every expression.
  const MaterialMesh fine = material_mesh(id, opt.material_step_mm);
  const MaterialMesh gt = material_mesh(id, opt.gt_step_mm);
  const Eigen::MatrixXd P0 = evaluate(id, Expression::neutral, fine.UV);  // #V by 3
  Eigen::MatrixXd fine_albedo(fine.UV.rows(), 3);
  parallel_for(fine.UV.rows(), [&](std::ptrdiff_t i) {
    fine_albedo.row(i) = albedo(id, fine.UV(i, 0), fine.UV(i, 1)).transpose();
  });
  std::vector<int> eye_vertices;  // whose colour follows the expression
  for (Eigen::Index i = 0; i < fine.UV.rows(); ++i)
    if (in_eye_region(id, fine.UV(i, 0), fine.UV(i, 1))) eye_vertices.push_back(int(i));
  // gt vertices carry their material point as vt, normalised to the material domain.
  Eigen::MatrixXd gt_tc(gt.UV.rows(), 2);
  gt_tc.col(0) = (gt.UV.col(0).array() - kUMin) / (kUMax - kUMin);
  gt_tc.col(1) = (gt.UV.col(1).array() - kVMin) / (kVMax - kVMin);

  // Landmarks as material points: the iBUG-68 points of the face, turned into the 48 by
  // the convention's rules on the neutral surface; constructed points go back to (u, v)
  // through the triangle they landed on.
  const Eigen::Matrix<double, 68, 2> ibug_uv = ibug68_material(id);
  Eigen::Matrix<double, landmarks::kCount, 2> lm_uv;
  const auto neutral_query = std::make_unique<geometry::MeshQuery>(P0, fine.F);
  {
    const geometry::MeshQuery& neutral = *neutral_query;
    landmarks::Ibug68 ibug;
    for (int k = 0; k < 68; ++k)
      ibug.points[std::size_t(k)] = neutral_point(id, ibug_uv(k, 0), ibug_uv(k, 1));
    const landmarks::Conversion conv = landmarks::landmarks_from_ibug68(ibug, neutral, "sample face");
    for (int i = 0; i < landmarks::kCount; ++i) {
      const auto near = neutral.closest_point(conv.landmarks.P.row(i).transpose());
      if (!near) throw Error("sample: landmark '" + std::string(landmarks::names()[i]) + "' is off the face");
      Eigen::Vector2d uv = Eigen::Vector2d::Zero();
      for (int k = 0; k < 3; ++k) uv += near->bary[k] * fine.UV.row(fine.F(near->face, k)).transpose();
      lm_uv.row(i) = uv.transpose();
    }
    // Points the rules take as given keep their exact material point.
    for (int i = 0; i < landmarks::kCount; ++i) {
      const int n = kGivenIbug[std::size_t(i)];
      if ((n > 0) != (conv.how[std::size_t(i)] == landmarks::Construction::given))
        throw Error("sample: facerig-48 point '" + std::string(landmarks::names()[i]) +
                    "' is constructed differently from what the sample face assumes");
      if (n > 0) lm_uv.row(i) = ibug_uv.row(n - 1);
    }
  }

  const MouthStrip strip = mouth_strip(id, fine, opt.material_step_mm);
  Camera cam;
  cam.focal = 1000 / opt.pixel_mm;
  cam.width = int(std::lround(180 / opt.pixel_mm));
  cam.height = int(std::lround(230 / opt.pixel_mm));

  Rng motion_rng(hash_of(0x40710Bu, opt.seed));
  Rng landmark_rng(hash_of(0x1A4D3Au, opt.seed));
  nlohmann::ordered_json subject;
  subject["name"] = "sample-s" + std::to_string(opt.seed);
  subject["units"] = "mm";
  subject["expressions"] = nlohmann::ordered_json::object();
  nlohmann::ordered_json truth_captures = nlohmann::ordered_json::object();

  for (int k = 0; k < total; ++k) {
    const Expression e = kExpressions[std::size_t(k)];
    const std::string name(expression_name(e));
    const Rigid motion = e == Expression::neutral
                             ? Rigid{}
                             : head_motion(motion_rng, head_centre(id), opt.max_rotation_deg,
                                           opt.max_translation_mm);

    // The scan of the moved, deformed fine surface.
    ScanSettings ss;
    ss.noise_mm = opt.noise_mm;
    ss.supersample = opt.texture_supersample;
    ss.noise_key = hash_of(0x5CA11u, opt.seed, std::uint64_t(k));
    // The neutral surface is the one the landmarks were placed on; others are built here.
    std::unique_ptr<geometry::MeshQuery> moved;
    Eigen::MatrixXd colours = fine_albedo;
    if (e != Expression::neutral) {
      const Eigen::MatrixXd Ve = evaluate(id, e, fine.UV, &P0);  // #V by 3, neutral frame
      moved = std::make_unique<geometry::MeshQuery>(motion.apply(Ve), fine.F);
      for (const int i : eye_vertices) {
        const Eigen::Vector2d at = Ve.row(i).head<2>().transpose();
        colours.row(i) = albedo(id, fine.UV(i, 0), fine.UV(i, 1), &at).transpose();
      }
    }
    std::unique_ptr<geometry::MeshQuery> mouth;
    if (strip.F.rows() > 0) {
      // The lip edges, 9 mm back into the head and 1 mm further apart.
      const Eigen::MatrixXd& Vf = moved ? moved->V() : P0;
      Eigen::MatrixXd Vm(Eigen::Index(strip.vertices.size()), 3);
      for (std::size_t j = 0; j < strip.vertices.size(); ++j) {
        const int i = strip.vertices[j];
        const double side = fine.UV(i, 1) > id.mouth_y ? 1 : -1;
        Vm.row(Eigen::Index(j)) = Vf.row(i) + (motion.R * Eigen::Vector3d(0, side, -9)).transpose();
      }
      mouth = std::make_unique<geometry::MeshQuery>(Vm, strip.F);
      ss.mouth = mouth.get();
    }
    Scan scan = scan_surface(moved ? *moved : *neutral_query, fine.UV, colours, cam, ss);
    moved.reset();
    scan.mesh.units = "mm";
    if (scan.mesh.F.rows() == 0) throw Error("sample: the scan of " + name + " is empty");
    const fs::path ply = dir / (name + ".ply");
    for (const auto& p : io::write_ply(ply, scan.mesh)) written.push_back(p);

    // Landmarks: the material points on this expression's true surface, moved onto the
    // scan (closest point), jittered along the scan and put back onto it.
    const geometry::MeshQuery scan_query(scan.mesh.V, scan.mesh.F);
    Eigen::Matrix<double, landmarks::kCount, 3> truth, snapped, noisy;
    nlohmann::ordered_json snap_distance = nlohmann::ordered_json::object();
    for (int i = 0; i < landmarks::kCount; ++i) {
      const Eigen::Vector3d p = motion(surface_point(id, e, lm_uv(i, 0), lm_uv(i, 1)));
      truth.row(i) = p.transpose();
      const auto s = scan_query.closest_point(p);
      if (!s) throw Error("sample: no scan near landmark " + std::string(landmarks::names()[i]));
      snapped.row(i) = s->point.transpose();
      snap_distance[std::string(landmarks::names()[i])] = s->distance;
      const Eigen::Vector3d a = scan.mesh.V.row(scan.mesh.F(s->face, 0)),
                            b = scan.mesh.V.row(scan.mesh.F(s->face, 1)),
                            c = scan.mesh.V.row(scan.mesh.F(s->face, 2));
      const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
      Eigen::Vector3d jitter(landmark_rng.normal(), landmark_rng.normal(), landmark_rng.normal());
      jitter *= opt.landmark_noise_mm;
      jitter -= jitter.dot(n) * n;
      const auto q = scan_query.closest_point(s->point + jitter);
      noisy.row(i) = (q ? q->point : s->point).transpose();
    }
    landmarks::Landmarks written_lm;
    written_lm.P = noisy;
    const fs::path lm_file = dir / (name + ".landmarks.json");
    landmarks::write_landmarks(lm_file, written_lm);
    written.push_back(lm_file);

    // Ground truth: the true surface in the scan's frame, and the landmark truth.
    Mesh truth_mesh;
    truth_mesh.V = rounded(motion.apply(evaluate(id, e, gt.UV)));
    truth_mesh.F = gt.F;
    truth_mesh.TC = gt_tc;
    truth_mesh.FTC = gt.F;
    truth_mesh.units = "mm";
    for (const auto& p : io::write_obj(dir / "gt" / (name + ".gt.obj"), truth_mesh)) written.push_back(p);

    nlohmann::ordered_json g;
    g["convention"] = "facerig-48";
    g["units"] = "mm";
    g["landmarks"] = named_points(truth);
    g["note"] =
        "landmarks: exact positions of the material points (the neutral's skin points carried into "
        "this expression) on the true surface, in this scan's frame (mm). landmarks_snapped: their "
        "closest scan points; the input file adds tangential noise and puts them back on the scan. "
        "material_uv: (u, v) in mm; a gt vertex's material point is its vt scaled to the domain.";
    g["landmarks_snapped"] = named_points(snapped);
    g["snap_distance_mm"] = snap_distance;
    nlohmann::ordered_json uv = nlohmann::ordered_json::object();
    for (int i = 0; i < landmarks::kCount; ++i)
      uv[std::string(landmarks::names()[i])] = {lm_uv(i, 0), lm_uv(i, 1)};
    g["material_uv"] = uv;
    g["material_domain"] = {{"u", {kUMin, kUMax}}, {"v", {kVMin, kVMax}}};
    g["rigid_motion"] = {
        {"rotation",
         {{motion.R(0, 0), motion.R(0, 1), motion.R(0, 2)},
          {motion.R(1, 0), motion.R(1, 1), motion.R(1, 2)},
          {motion.R(2, 0), motion.R(2, 1), motion.R(2, 2)}}},
        {"translation", point_json(motion.t)},
        {"note", "x_scan = rotation * x_model + translation; the model frame is the neutral's"}};
    nlohmann::ordered_json ib = nlohmann::ordered_json::array(), ib_uv = nlohmann::ordered_json::array();
    for (int n = 0; n < 68; ++n) {
      ib.push_back(point_json(motion(surface_point(id, e, ibug_uv(n, 0), ibug_uv(n, 1)))));
      ib_uv.push_back({ibug_uv(n, 0), ibug_uv(n, 1)});
    }
    g["ibug68"] = ib;
    g["ibug68_material_uv"] = ib_uv;
    g["gt_mesh"] = name + ".gt.obj";
    g["input_landmark_file"] = name + ".landmarks.json";
    g["input_noise_mm"] = opt.landmark_noise_mm;
    const fs::path gt_lm = dir / "gt" / (name + ".landmarks.gt.json");
    write_file_atomically(gt_lm, g.dump(1) + "\n");
    written.push_back(gt_lm);

    subject["expressions"][name] = {{"mesh", name + ".ply"}, {"landmarks", name + ".landmarks.json"}};
    truth_captures[name] = {{"scan", name + ".ply"},
                            {"vertices", scan.mesh.V.rows()},
                            {"triangles", scan.mesh.F.rows()},
                            {"rigid_motion", g["rigid_motion"]}};
    if (progress) progress(k + 1, total);
  }

  nlohmann::ordered_json truth;
  truth["generator"] = "facerig sample (src/sample)";
  truth["seed"] = opt.seed;
  truth["units"] = "mm";
  truth["camera"] = {{"centre", point_json(cam.centre)},
                     {"looking", "-z"},
                     {"focal_px", cam.focal},
                     {"width", cam.width},
                     {"height", cam.height},
                     {"note", "pinhole; pixel (0,0) top left; scan vertices are hit pixels in row-major order"}};
  truth["scanner"] = {{"depth_noise_mm", opt.noise_mm}, {"max_depth_jump_mm", ScanSettings{}.max_jump_mm},
                      {"texture_supersample", opt.texture_supersample}};
  truth["material_step_mm"] = opt.material_step_mm;
  truth["gt_step_mm"] = opt.gt_step_mm;
  truth["gt_vertices"] = gt.UV.rows();
  truth["gt_triangles"] = gt.F.rows();
  truth["captures"] = truth_captures;
  const fs::path truth_file = dir / "gt" / "truth.json";
  write_file_atomically(truth_file, truth.dump(1) + "\n");
  written.push_back(truth_file);

  // subject.json last: a folder that has it is complete.
  const fs::path subject_file = dir / "subject.json";
  write_file_atomically(subject_file, subject.dump(1) + "\n");
  written.push_back(subject_file);
  return written;
}

}  // namespace facerig::sample
