#include "reconstruct/model.h"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "caricature/average.h"
#include "align/rigid.h"
#include "core/error.h"
#include "core/files.h"
#include "core/stats.h"
#include "correspond/correspond.h"
#include "correspond/registered.h"
#include "geometry/mesh_query.h"
#include "geometry/fit_normals.h"
#include "geometry/normals.h"
#include "geometry/relax_on_surface.h"
#include "geometry/topology.h"
#include "geometry/visible_faces.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "io/sfm.h"
#include "landmarks/facerig48.h"

namespace fs = std::filesystem;

namespace facerig::reconstruct {

namespace {

// iBUG number -> source vertex id (-1 unknown). ICT: one 0-based id per line, line k = point
// k. eos's ibug_to_sfm.txt: TOML lines "k = id" under [landmark_mappings].
std::array<int, 68> read_ibug_vertex_ids(const fs::path& path, bool toml) {
  std::array<int, 68> ids;
  ids.fill(-1);
  std::istringstream in(read_file(path));
  std::string line;
  int k = 0;
  while (std::getline(in, line)) {
    line = line.substr(0, line.find('#'));
    if (line.find_first_not_of(" \t\r") == std::string::npos || line.find('[') != std::string::npos) continue;
    if (toml) {
      const auto eq = line.find('=');
      if (eq == std::string::npos) continue;
      const int n = std::stoi(line.substr(0, eq)), v = std::stoi(line.substr(eq + 1));
      if (n >= 1 && n <= 68) ids[std::size_t(n - 1)] = v;
    } else if (k < 68) {
      ids[std::size_t(k++)] = std::stoi(line);
    }
  }
  return ids;
}

IbugLayout ibug_from_vertex_ids(const std::array<int, 68>& ids, const Eigen::MatrixXd& source_V, const Mesh& corresponded) {
  Eigen::MatrixX3d P = Eigen::MatrixX3d::Constant(68, 3, std::numeric_limits<double>::quiet_NaN());
  for (int k = 0; k < 68; ++k)
    if (ids[std::size_t(k)] >= 0 && ids[std::size_t(k)] < source_V.rows()) P.row(k) = source_V.row(ids[std::size_t(k)]);
  const geometry::MeshQuery t(corresponded.V, corresponded.F);
  return locate_ibug68(t, P);
}

// Where the template's points lie on the source mean: the corresponded points with their
// spacing evened out over the source's surface (relax_on_surface; landmarks, the template's
// border and points off the source stay), and each point's offset from the source (nonzero
// only over the source's holes, where the template spans them).
struct Resampled {
  std::vector<geometry::SurfacePoint> at, at_corresponded;  // relaxed; as corresponded
  Eigen::MatrixXd offset;  // #V by 3
};

Resampled resample_on(const geometry::MeshQuery& surface, const Mesh& corresponded, double on_tol) {
  Resampled r;
  r.at_corresponded = correspond::locate_on(surface, corresponded.V);
  const auto& at0 = r.at_corresponded;
  r.offset = corresponded.V - correspond::carry_points(at0, surface.F(), surface.V());
  const geometry::Borders borders = geometry::find_borders(corresponded.F, corresponded.V.rows());
  std::vector<bool> pinned(std::size_t(corresponded.V.rows()));
  for (std::size_t i = 0; i < pinned.size(); ++i) {
    const bool on = at0[i].distance <= on_tol;
    pinned[i] = i < std::size_t(landmarks::kCount) || borders.vertex[i] || !on;
    if (on) r.offset.row(Eigen::Index(i)).setZero();
  }
  r.at = geometry::relax_on_surface(corresponded.V, corresponded.F, surface, pinned);
  for (std::size_t i = 0; i < pinned.size(); ++i)
    if (pinned[i]) r.at[i] = at0[i];
  return r;
}

// Source meshes (one vertex numbering) carried onto the template's points. The mean's points
// lie on the source's flat triangles, whose facets the finer template would show as ripples in
// its shading; so the mean is moved along its normals until its shading is the source's smooth
// shading (geometry/fit_normals.h). The modes stay differences of the flat carried points:
// their facets cancel against the mean's to first order.
struct Carrier {
  std::vector<geometry::SurfacePoint> at;
  Eigen::MatrixXi F;
  Eigen::MatrixXd flat_mean;  // the source mean at the template's points

  Carrier(const std::vector<geometry::SurfacePoint>& at_, const Eigen::MatrixXi& F_, const Eigen::MatrixXd& mean)
      : at(at_), F(F_), flat_mean(correspond::carry_points(at, F, mean)) {}
  /// The template's displacement for the source mesh V (the mean's numbering).
  Eigen::MatrixXd displacement(const Eigen::MatrixXd& V) const { return correspond::carry_points(at, F, V) - flat_mean; }
  /// The template mean: on the source (plus `offset` over its holes, where it stays), shaded as
  /// the source is.
  Eigen::MatrixXd mean(const Eigen::MatrixXd& source_mean, const Eigen::MatrixXd& offset, const Eigen::MatrixXi& Ft) const {
    Eigen::MatrixXd target = geometry::interpolated_normals(at, F, vertex_normals(source_mean, F));
    for (Eigen::Index i = 0; i < target.rows(); ++i)
      if (offset.row(i).squaredNorm() > 0) target.row(i).setZero();
    // mu = 1: the shading nearly as close as a looser fit gives (ICT 0.96 degrees mean against
    // 0.79 at mu = 0.01) while the mean moves a tenth as far (0.004 mm mean, 0.15 max, against
    // 0.03 and 1.6). Detection fits this surface to scans and is better served by the source's
    // own geometry.
    return geometry::fit_normals(flat_mean + offset, Ft, target, 1.0);
  }
};

// The resampling figure: degrees between the template's vertex normals (flat: as corresponded,
// on the source's triangles; smooth: relaxed and fitted to the source's shading) and the
// source's interpolated normals at the same points, over the template vertices that lie on
// the source (within `on_tol` of it); and how far the fit moved the mean off the triangles.
FaceModel::Resampling resampling_figure(const Eigen::MatrixXd& flat, const std::vector<geometry::SurfacePoint>& at_flat,
                                        const Eigen::MatrixXd& smooth, const std::vector<geometry::SurfacePoint>& at,
                                        const Eigen::MatrixXi& Ft, const Eigen::MatrixXd& Vs, const Eigen::MatrixXi& Fs,
                                        double on_tol) {
  const Eigen::MatrixXd Ns = vertex_normals(Vs, Fs);
  auto angles = [&](const Eigen::MatrixXd& V, const std::vector<geometry::SurfacePoint>& on) {
    const Eigen::MatrixXd want = geometry::interpolated_normals(on, Fs, Ns);
    const Eigen::MatrixXd N = vertex_normals(V, Ft);
    std::vector<double> a;
    for (std::size_t i = 0; i < on.size(); ++i) {
      const auto r = Eigen::Index(i);
      if (on[i].distance > on_tol || N.row(r).squaredNorm() == 0 || want.row(r).squaredNorm() == 0) continue;
      a.push_back(std::acos(std::clamp(N.row(r).dot(want.row(r)), -1.0, 1.0)) * 180 / M_PI);
    }
    return a;
  };
  const Summary f = summarize(angles(flat, at_flat)), s = summarize(angles(smooth, at));
  return {f.mean, f.p95, s.mean, s.p95, 0, 0};
}

// The template mean on a source mean (Vs, Fs; `surface` built from it), resampled as above:
// the carrier for the source's other meshes, the mean written, the same mean as a mesh (for
// locating the iBUG points), and the figure, `moved` in the source's units times `to_mm`.
struct ResampledMean {
  Carrier carry;
  Mesh mesh;
  FaceModel::Resampling figure;
};

ResampledMean resample_mean(const geometry::MeshQuery& surface, const Mesh& corresponded, const Eigen::MatrixXd& Vs,
                            const Eigen::MatrixXi& Fs, double on_tol, double to_mm) {
  const Resampled rs = resample_on(surface, corresponded, on_tol);
  ResampledMean r{Carrier(rs.at, Fs, Vs), corresponded, {}};
  r.mesh.V = r.carry.mean(Vs, rs.offset, corresponded.F);
  r.figure = resampling_figure(corresponded.V, rs.at_corresponded, r.mesh.V, rs.at, corresponded.F, Vs, Fs, on_tol);
  std::vector<double> moved;
  for (Eigen::Index i = 0; i < r.mesh.V.rows(); ++i)
    moved.push_back((r.mesh.V.row(i) - r.carry.flat_mean.row(i) - rs.offset.row(i)).norm() * to_mm);
  const Summary m = summarize(moved);
  r.figure.moved_mean_mm = m.mean;
  r.figure.moved_max_mm = m.max;
  return r;
}

// The points of the convention that lie on an edge where the skin turns in, out of a
// scanner's view: the lid margins and eye corners (28-35), the inner lip line (14-21).
std::vector<int> turning_in_points() {
  std::vector<int> ids;
  for (int k = landmarks::index_of("eye_outer_r"); k <= landmarks::index_of("eye_lower_l"); ++k) ids.push_back(k);
  for (int k = landmarks::kContourCount; k < landmarks::kContourCount + landmarks::kMouthCount; ++k) ids.push_back(k);
  return ids;
}

// The triangles of a face mesh that a scanner's cameras see (geometry/visible_faces.h), the
// rest dropped: views from the face frame's front turned up to 60 degrees to each side and 30
// up and down, as a multi-view scanner covers a face. The vertices keep their numbering.
Mesh outer_skin(const Mesh& mesh, const landmarks::Landmarks& lm) {
  const geometry::MeshQuery q(mesh.V, mesh.F);
  const std::vector<bool> seen =
      geometry::visible_faces(q, geometry::scanner_views(landmarks::face_axes(lm), {-60, -30, 0, 30, 60}, {-30, 0, 30}));
  // The eyelids' and the lips' inner sides stay (what lies within 0.1 h of such a point): those
  // points lie where the skin turns in, and the template's eyes and mouth follow them. Without
  // it, sim-dev's ARKit eye shapes erred more (worst 0.289 -> 0.318 of the size on ict-s001,
  // 0.478 -> 0.493 on ict-s003; with the eye openings also filled like a scan's holes, 0.40 and
  // 0.57).
  const double h = landmarks::face_size(lm);
  const std::vector<int> turning_in = turning_in_points();
  std::vector<bool> keep = seen;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::RowVector3d c = (mesh.V.row(mesh.F(f, 0)) + mesh.V.row(mesh.F(f, 1)) + mesh.V.row(mesh.F(f, 2))) / 3;
    for (int k : turning_in)
      if ((c - lm[k]).norm() < 0.1 * h) keep[std::size_t(f)] = true;
  }
  Mesh out = mesh;
  Eigen::Index n = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    if (keep[std::size_t(f)]) {
      out.F.row(n) = mesh.F.row(f);
      if (mesh.FTC.rows() == mesh.F.rows()) out.FTC.row(n) = mesh.FTC.row(f);
      ++n;
    }
  out.F.conservativeResize(n, 3);
  if (mesh.FTC.rows() == mesh.F.rows()) out.FTC.conservativeResize(n, 3);
  spdlog::debug("outer skin: {} of {} triangles seen", n, mesh.F.rows());
  return out;
}

}  // namespace

std::vector<double> FaceModel::mode_rms() const {
  std::vector<double> out;
  for (const auto& m : modes) out.push_back(std::sqrt(m.D.rowwise().squaredNorm().mean()));
  return out;
}

FaceModel model_from_faces(const std::vector<Mesh>& faces, const std::vector<std::string>& names, int max_modes,
                           bool with_scale) {
  if (faces.size() < 2) throw Error("model: give two or more faces");
  caricature::AverageOptions o;
  o.with_scale = with_scale;
  o.max_modes = max_modes;
  caricature::FaceAverage avg = caricature::average_faces(faces, names, o);
  FaceModel m;
  m.mean = std::move(avg.mesh);
  for (std::size_t i = 0; i < m.mean.targets.size(); ++i)
    m.modes.push_back({"mode_" + std::to_string(i + 1), std::move(m.mean.targets[i].D)});
  m.mean.targets.clear();
  m.source = "principal components of " + std::to_string(faces.size()) + " faces";
  return m;
}

void set_expressions_from_rigs(FaceModel& model, const std::vector<rig::Rig>& rigs) {
  std::vector<std::string> order;
  std::map<std::string, std::pair<Eigen::MatrixXd, int>> sum;
  for (const auto& r : rigs) {
    if (r.neutral.V.rows() != model.mean.V.rows())
      throw Error("a rig of " + std::to_string(r.neutral.V.rows()) + " vertices is not in the model's topology (" +
                  std::to_string(model.mean.V.rows()) + ")");
    const align::RigidTransform T = align::weighted_procrustes(r.neutral.V, model.mean.V, {}, true);
    for (const auto& s : r.shapes) {
      const Eigen::MatrixXd D = T.scale * s.D * T.R.transpose();
      auto [it, fresh] = sum.try_emplace(s.name, Eigen::MatrixXd::Zero(D.rows(), 3), 0);
      if (fresh) order.push_back(s.name);
      it->second.first += D;
      ++it->second.second;
    }
  }
  model.expressions.clear();
  for (const auto& name : order) model.expressions.push_back({name, sum[name].first / sum[name].second});
}

FaceModel import_ict_model(const fs::path& dir, int max_modes, const std::function<void(int, int)>& progress,
                           const fs::path& expressions) {
  const fs::path neutral_path = dir / "generic_neutral_mesh.obj", lm_path = dir / "facerig48.json";
  for (const auto& p : {neutral_path, lm_path})
    if (!fs::exists(p)) throw file_error(p, "not found: an ICT-FaceKit folder holds generic_neutral_mesh.obj and facerig48.json");
  Mesh neutral = io::read_mesh(neutral_path);
  const double to_mm = 10;  // ICT-FaceKit is in cm
  const auto ids = nlohmann::json::parse(read_file(lm_path));
  if (!ids.contains("landmark_vertices")) throw file_error(lm_path, "has no \"landmark_vertices\"");
  const landmarks::Landmarks lm = landmarks::landmarks_from_vertices(ids["landmark_vertices"], neutral.V, lm_path.string());
  // The template goes onto the skin a scanner would see: ICT's face mesh also models the
  // nostrils' inside, into which the projection reached (folds at both nostril wings of every
  // ICT-based face: docs/reconstruct.md's figure of 2026-12-21).
  neutral = outer_skin(neutral, lm);
  const geometry::MeshQuery surface(neutral.V, neutral.F);
  correspond::CorrespondResult c = correspond::correspond(neutral, surface, lm, {}, neutral_path.string());
  const ResampledMean rm = resample_mean(surface, c.mesh, neutral.V, neutral.F, 1e-4, to_mm);
  const Carrier& carry = rm.carry;
  FaceModel m;
  m.mean = rm.mesh;
  m.resampling = rm.figure;
  m.mean.V *= to_mm;
  m.mean.units = "mm";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir / "identities"))
    if (e.path().extension() == ".obj") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw file_error(dir / "identities", "holds no identity*.obj modes");
  if (int(files.size()) > max_modes) files.resize(std::size_t(max_modes));
  for (std::size_t i = 0; i < files.size(); ++i) {
    const Mesh mode = io::read_mesh(files[i], {.load_texture = false});
    if (mode.V.rows() != neutral.V.rows())
      throw file_error(files[i], "has " + std::to_string(mode.V.rows()) + " vertices, the neutral " +
                                     std::to_string(neutral.V.rows()) + ": not the same model");
    m.modes.push_back({"mode_" + std::to_string(i + 1), carry.displacement(mode.V) * to_mm});
    if (progress) progress(int(i + 1), int(files.size()));
  }
  if (!expressions.empty()) {
    if (!fs::is_directory(expressions)) throw file_error(expressions, "is not a folder of ICT-FaceKit expression OBJs");
    std::vector<fs::path> shapes;
    for (const auto& e : fs::directory_iterator(expressions))
      if (e.path().extension() == ".obj") shapes.push_back(e.path());
    std::sort(shapes.begin(), shapes.end());
    if (shapes.empty()) throw file_error(expressions, "holds no expression OBJs");
    for (const auto& f : shapes) {
      const Mesh shape = io::read_mesh(f, {.load_texture = false});
      if (shape.V.rows() != neutral.V.rows())
        throw file_error(f, "has " + std::to_string(shape.V.rows()) + " vertices, the neutral " +
                                std::to_string(neutral.V.rows()) + ": not the same model");
      m.expressions.push_back({f.stem().string(), carry.displacement(shape.V) * to_mm});
    }
  }
  const fs::path ibug_path = dir / "ict_multipie68_landmark_vertex_indices.txt";
  if (fs::exists(ibug_path)) m.ibug68 = ibug_from_vertex_ids(read_ibug_vertex_ids(ibug_path, false), neutral.V, rm.mesh);
  m.source = "ICT-FaceKit identity modes (" + dir.string() + "), resampled into the facerig-48 template";
  return m;
}

FaceModel import_sfm_model(const fs::path& shape, const fs::path& blendshapes, int max_modes) {
  const io::SfmShapeModel sfm = io::read_sfm_shape(shape);
  const fs::path lm_path = shape.parent_path() / "facerig48.json";
  if (!fs::exists(lm_path)) throw file_error(lm_path, "not found: the model's facerig-48 landmark vertices sit beside it");
  const auto ids = nlohmann::json::parse(read_file(lm_path));
  if (!ids.contains("landmark_vertices")) throw file_error(lm_path, "has no \"landmark_vertices\"");
  Mesh mean;
  mean.V = sfm.mean;
  mean.F = sfm.F;
  mean.units = "mm";
  const landmarks::Landmarks lm = landmarks::landmarks_from_vertices(ids["landmark_vertices"], mean.V, lm_path.string());
  const geometry::MeshQuery surface(mean.V, mean.F);
  const correspond::CorrespondResult c = correspond::correspond(mean, surface, lm, {}, shape.string());
  const ResampledMean rm = resample_mean(surface, c.mesh, sfm.mean, sfm.F, 1e-3, 1.0);
  const Carrier& carry = rm.carry;
  FaceModel m;
  m.mean = rm.mesh;
  m.resampling = rm.figure;
  m.mean.units = "mm";
  const Eigen::Index n = sfm.mean.rows();
  for (Eigen::Index k = 0; k < std::min<Eigen::Index>(sfm.basis.cols(), max_modes); ++k) {
    const Eigen::VectorXd col = sfm.basis.col(k) * std::sqrt(std::max(0.0, sfm.eigenvalues[k]));
    const Eigen::MatrixXd D = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(col.data(), n, 3);
    m.modes.push_back({"mode_" + std::to_string(k + 1), carry.displacement(sfm.mean + D)});
  }
  if (!blendshapes.empty())
    for (const auto& b : io::read_sfm_blendshapes(blendshapes, n))
      m.expressions.push_back({b.name == "happiness" ? "joy" : b.name, carry.displacement(sfm.mean + b.D)});
  const fs::path ibug_path = shape.parent_path() / "ibug_to_sfm.txt";
  if (fs::exists(ibug_path)) m.ibug68 = ibug_from_vertex_ids(read_ibug_vertex_ids(ibug_path, true), mean.V, rm.mesh);
  m.source = "Surrey Face Model (" + shape.string() + "), resampled into the facerig-48 template";
  return m;
}

void write_model(const fs::path& path, const FaceModel& model) {
  Mesh out = model.mean;
  out.targets = model.modes;
  std::vector<std::string> modes, expressions;
  for (const auto& t : model.modes) modes.push_back(t.name);
  for (const auto& t : model.expressions) {
    out.targets.push_back(t);
    expressions.push_back(t.name);
  }
  nlohmann::json extras;
  extras["model"] = {{"kind", "pca"},
                     {"modes", modes},
                     {"expressions", expressions},
                     {"mode_rms_mm", model.mode_rms()},
                     {"coefficients", "each mode's morph target is one standard deviation: coefficients are N(0, 1)"},
                     {"source", model.source}};
  if (model.resampling)
    extras["model"]["resampling_normal_angle_deg"] = {
        {"flat", {{"mean", model.resampling->flat_mean_deg}, {"p95", model.resampling->flat_p95_deg}}},
        {"smooth", {{"mean", model.resampling->smooth_mean_deg}, {"p95", model.resampling->smooth_p95_deg}}},
        {"meaning", "degrees between the mean's vertex normals and the source mean's smooth normals at the same points; "
                    "flat: the template as corresponded, on the source's triangles; smooth: its spacing evened out and "
                    "moved along its normals to the source's smooth shading (written)"},
        {"moved_mm", {{"mean", model.resampling->moved_mean_mm}, {"max", model.resampling->moved_max_mm}}}};
  bool any_ibug = false;
  for (const auto& p : model.ibug68) any_ibug = any_ibug || p.has_value();
  if (any_ibug) extras["model"]["ibug68"] = ibug68_to_json(model.ibug68);
  io::write_glb(path, out, extras);
}

FaceModel read_model(const fs::path& path) {
  // A glTF model is read once (its mesh and its extras from the same bytes: ICT's with its
  // expressions is 13 MB).
  Mesh mesh;
  nlohmann::json extras;
  if (extension_of(path) == ".glb" || extension_of(path) == ".gltf") {
    io::GltfFile file = io::read_gltf_file(path);
    mesh = std::move(file.mesh);
    extras = std::move(file.facerig_extras);
  } else {
    mesh = io::read_mesh(path);
  }
  const nlohmann::json info = extras.contains("model") ? extras["model"] : nlohmann::json::object();
  std::vector<std::string> expression_names;
  if (info.contains("expressions") && info["expressions"].is_array()) expression_names = info["expressions"].get<std::vector<std::string>>();
  FaceModel m;
  for (auto& t : mesh.targets) {
    const bool expr = std::find(expression_names.begin(), expression_names.end(), t.name) != expression_names.end();
    (expr ? m.expressions : m.modes).push_back(std::move(t));
  }
  mesh.targets.clear();
  if (m.modes.empty()) throw file_error(path, "has no modes (morph targets): make a model with facerig model build or model import");
  m.mean = std::move(mesh);
  m.source = info.value("source", path.string());
  if (info.contains("ibug68")) m.ibug68 = ibug68_from_json(info["ibug68"], path.string());
  return m;
}

}  // namespace facerig::reconstruct
