// facerig convert: between mesh formats, re-oriented, scaled and moved.
#include "app/verbs.h"

#include <cmath>
#include <Eigen/LU>

#include "app/inputs.h"
#include "app/output.h"
#include "core/error.h"
#include "core/text.h"
#include "io/mesh_io.h"

namespace facerig::app {
namespace fs = std::filesystem;

namespace {
// "-y,-x,-z" -> the signed permutation taking old coordinates to new ones.
Eigen::Matrix3d parse_axes(const std::string& text) {
  const auto parts = split_trimmed(text, ',');
  const std::string what = "--axes \"" + text + "\"";
  if (parts.size() != 3) throw Error(what + ": give three signed axes, e.g. -y,-x,-z");
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  for (int row = 0; row < 3; ++row) {
    std::string p(parts[std::size_t(row)]);
    double sign = 1;
    if (!p.empty() && (p[0] == '-' || p[0] == '+')) {
      sign = p[0] == '-' ? -1 : 1;
      p = p.substr(1);
    }
    if (p.size() != 1 || p[0] < 'x' || p[0] > 'z') throw Error(what + ": '" + std::string(parts[std::size_t(row)]) + "' is not one of x y z -x -y -z");
    A(row, p[0] - 'x') = sign;
  }
  if ((A.cwiseAbs().colwise().sum().array() != 1).any()) throw Error(what + ": each of x, y, z must appear once");
  if (A.determinant() < 0)
    throw Error(what + " mirrors the mesh (determinant -1), which would turn the face inside out; negate one more axis");
  return A;
}

Eigen::RowVector3d parse_vector3(const std::string& text, const std::string& option) {
  const auto parts = split_trimmed(text, ',');
  if (parts.size() != 3) throw Error(option + " \"" + text + "\": give X,Y,Z");
  Eigen::RowVector3d v;
  for (int i = 0; i < 3; ++i) {
    double x = 0;
    if (!parse_number(parts[std::size_t(i)], x) || !std::isfinite(x))
      throw Error(option + " \"" + text + "\": '" + std::string(parts[std::size_t(i)]) + "' is not a number");
    v[i] = x;
  }
  return v;
}
}  // namespace

int run_convert(const ConvertArgs& a) {
  io::ReadOptions ro;
  ro.gltf_mesh = a.gltf_mesh;
  ro.morph_target = a.morph_target;
  check_units_option(a.units, "convert");
  Mesh mesh = io::read_mesh(a.in, ro);
  // convert's --units relabels: the numbers stay, the recorded units become these, even where
  // the file recorded others (a GLB that claims metres for millimetres).
  if (!a.units.empty()) mesh.units = a.units;
  apply_units(mesh);
  if (!a.axes.empty()) {
    const Eigen::Matrix3d A = parse_axes(a.axes);
    mesh.V = mesh.V * A.transpose();
    for (auto& t : mesh.targets) t.D = t.D * A.transpose();
  }
  if (a.scale != 1) {
    if (!(a.scale > 0) || !std::isfinite(a.scale)) throw Error("--scale must be a positive number");
    mesh.V *= a.scale;
    for (auto& t : mesh.targets) t.D *= a.scale;
  }
  if (!a.translate.empty()) mesh.V.rowwise() += parse_vector3(a.translate, "--translate");
  io::WriteOptions wo;
  wo.ply_ascii = a.ascii;
  print_written(io::write_mesh(a.out, mesh, wo));
  return 0;
}


}  // namespace facerig::app
