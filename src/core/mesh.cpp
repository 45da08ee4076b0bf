#include "core/mesh.h"

#include <Eigen/Geometry>
#include <cmath>

#include "core/error.h"

namespace facerig {

bool Mesh::has_per_vertex_uv() const {
  return TC.rows() == V.rows() && FTC.rows() == F.rows() && FTC == F;
}

namespace {
// First non-finite entry, as "row r" text, or "" when all are finite.
std::string first_non_finite(const Eigen::MatrixXd& M) {
  for (Eigen::Index r = 0; r < M.rows(); ++r)
    for (Eigen::Index c = 0; c < M.cols(); ++c)
      if (!std::isfinite(M(r, c))) return std::to_string(r);
  return {};
}
void check_ids(const Eigen::MatrixXi& I, Eigen::Index count, const std::string& source,
               const char* what, const char* of) {
  for (Eigen::Index f = 0; f < I.rows(); ++f)
    for (Eigen::Index c = 0; c < 3; ++c)
      if (I(f, c) < 0 || I(f, c) >= count)
        throw Error(source + ": face " + std::to_string(f) + " uses " + what + " " +
                    std::to_string(I(f, c)) + " but the mesh has " + std::to_string(count) + " " +
                    of);
}
}  // namespace

void validate_mesh(const Mesh& m, const std::string& source) {
  if (m.V.rows() == 0) throw Error(source + ": mesh has no vertices");
  if (m.V.cols() != 3) throw Error(source + ": positions must have 3 columns");
  if (m.F.rows() == 0) throw Error(source + ": mesh has no faces");
  if (m.F.cols() != 3) throw Error(source + ": faces must be triangles");
  if (auto r = first_non_finite(m.V); !r.empty())
    throw Error(source + ": vertex " + r + " has a non-finite coordinate");
  check_ids(m.F, m.V.rows(), source, "vertex", "vertices");
  if (m.TC.rows() == 0 && m.FTC.rows() > 0)
    throw Error(source + ": faces name texture coordinates but there are none");
  if (m.TC.rows() > 0) {
    if (m.TC.cols() != 2) throw Error(source + ": texture coordinates must have 2 columns");
    if (m.FTC.rows() != m.F.rows() || m.FTC.cols() != 3)
      throw Error(source + ": texture-coordinate faces do not match the faces");
    if (auto r = first_non_finite(m.TC); !r.empty())
      throw Error(source + ": texture coordinate " + r + " is not finite");
    check_ids(m.FTC, m.TC.rows(), source, "texture coordinate", "texture coordinates");
  }
  if (m.VC.rows() > 0) {
    if (m.VC.rows() != m.V.rows() || m.VC.cols() != 3)
      throw Error(source + ": vertex colours do not match the vertices");
    if (auto r = first_non_finite(m.VC); !r.empty())
      throw Error(source + ": colour of vertex " + r + " is not finite");
  }
  for (const MorphTarget& t : m.targets) {
    if (t.D.rows() != m.V.rows() || t.D.cols() != 3)
      throw Error(source + ": morph target '" + t.name + "' has " + std::to_string(t.D.rows()) +
                  " vertices, the mesh " + std::to_string(m.V.rows()));
    if (auto r = first_non_finite(t.D); !r.empty())
      throw Error(source + ": morph target '" + t.name + "' vertex " + r + " is not finite");
  }
}

Eigen::MatrixXd per_vertex_uv(const Mesh& m) {
  if (m.has_per_vertex_uv()) return m.TC;
  Eigen::MatrixXd UV = Eigen::MatrixXd::Zero(m.V.rows(), 2);
  if (!m.has_uv()) return UV;
  std::vector<bool> seen(m.V.rows(), false);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = m.F(f, c);
      if (!seen[v]) {
        seen[v] = true;
        UV.row(v) = m.TC.row(m.FTC(f, c));
      }
    }
  return UV;
}

Eigen::MatrixXd vertex_normals(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(V.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::RowVector3d n = (b - a).cross(c - a).transpose();  // length = 2 * area
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += n;
  }
  for (Eigen::Index v = 0; v < N.rows(); ++v) {
    const double len = N.row(v).norm();
    if (len > 0) N.row(v) /= len;
  }
  return N;
}

Eigen::Matrix<double, 2, 3> bounds(const Eigen::MatrixXd& V) {
  Eigen::Matrix<double, 2, 3> B = Eigen::Matrix<double, 2, 3>::Zero();
  if (V.rows() == 0) return B;
  B.row(0) = V.colwise().minCoeff();
  B.row(1) = V.colwise().maxCoeff();
  return B;
}

double metres_per_unit(const std::string& units) {
  if (units == "mm") return 1e-3;
  if (units == "cm") return 1e-2;
  if (units == "dm") return 1e-1;
  if (units == "m") return 1.0;
  throw Error("unknown units '" + units + "' (use mm, cm, dm or m)");
}

}  // namespace facerig
