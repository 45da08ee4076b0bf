#include "reconstruct/model.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "caricature/average.h"
#include "align/rigid.h"
#include "core/error.h"
#include "core/files.h"
#include "correspond/correspond.h"
#include "correspond/registered.h"
#include "geometry/mesh_query.h"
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
  const geometry::MeshQuery surface(neutral.V, neutral.F);
  correspond::CorrespondResult c = correspond::correspond(neutral, surface, lm, {}, neutral_path.string());
  const auto at = correspond::locate_on(surface, c.mesh.V);
  FaceModel m;
  m.mean = c.mesh;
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
    m.modes.push_back({"mode_" + std::to_string(i + 1),
                       (correspond::carry_points(at, neutral.F, mode.V) - c.mesh.V) * to_mm});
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
      m.expressions.push_back({f.stem().string(), (correspond::carry_points(at, neutral.F, shape.V) - c.mesh.V) * to_mm});
    }
  }
  const fs::path ibug_path = dir / "ict_multipie68_landmark_vertex_indices.txt";
  if (fs::exists(ibug_path)) m.ibug68 = ibug_from_vertex_ids(read_ibug_vertex_ids(ibug_path, false), neutral.V, c.mesh);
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
  const auto at = correspond::locate_on(surface, c.mesh.V);
  FaceModel m;
  m.mean = c.mesh;
  m.mean.units = "mm";
  const Eigen::Index n = sfm.mean.rows();
  for (Eigen::Index k = 0; k < std::min<Eigen::Index>(sfm.basis.cols(), max_modes); ++k) {
    const Eigen::VectorXd col = sfm.basis.col(k) * std::sqrt(std::max(0.0, sfm.eigenvalues[k]));
    const Eigen::MatrixXd D = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(col.data(), n, 3);
    m.modes.push_back({"mode_" + std::to_string(k + 1), correspond::carry_points(at, sfm.F, D)});
  }
  if (!blendshapes.empty())
    for (const auto& b : io::read_sfm_blendshapes(blendshapes, n))
      m.expressions.push_back({b.name == "happiness" ? "joy" : b.name, correspond::carry_points(at, sfm.F, b.D)});
  const fs::path ibug_path = shape.parent_path() / "ibug_to_sfm.txt";
  if (fs::exists(ibug_path)) m.ibug68 = ibug_from_vertex_ids(read_ibug_vertex_ids(ibug_path, true), mean.V, c.mesh);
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
  bool any_ibug = false;
  for (const auto& p : model.ibug68) any_ibug = any_ibug || p.has_value();
  if (any_ibug) extras["model"]["ibug68"] = ibug68_to_json(model.ibug68);
  io::write_glb(path, out, extras);
}

FaceModel read_model(const fs::path& path) {
  Mesh mesh = io::read_mesh(path);
  nlohmann::json extras;
  if (extension_of(path) == ".glb" || extension_of(path) == ".gltf") extras = io::read_gltf_facerig_extras(path);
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
