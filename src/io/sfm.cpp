#include "io/sfm.h"

#include <cstring>

#include "core/error.h"
#include "core/files.h"

namespace facerig::io {

namespace {
// A bounds-checked little-endian reader over the whole file.
struct Reader {
  const std::string& b;
  std::size_t at = 0;
  std::filesystem::path path;
  template <class T>
  T get(const char* what) {
    if (at + sizeof(T) > b.size()) throw file_error(path, std::string("ends inside ") + what);
    T v;
    std::memcpy(&v, b.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
  }
  Eigen::MatrixXd matrix(const char* what, long max_values = 100'000'000) {
    const auto rows = get<std::int32_t>(what), cols = get<std::int32_t>(what);
    if (rows < 0 || cols < 0 || long(rows) * long(cols) > max_values)
      throw file_error(path, std::string(what) + ": impossible size " + std::to_string(rows) + " x " + std::to_string(cols));
    if (at + std::size_t(rows) * std::size_t(cols) * 4 > b.size()) throw file_error(path, std::string("ends inside ") + what);
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index c = 0; c < cols; ++c)  // column-major, as cereal writes Eigen matrices
      for (Eigen::Index r = 0; r < rows; ++r) {
        float f;
        std::memcpy(&f, b.data() + at, 4);
        at += 4;
        m(r, c) = f;
      }
    if (!m.allFinite()) throw file_error(path, std::string(what) + " holds values that are not finite");
    return m;
  }
};
}  // namespace

SfmShapeModel read_sfm_shape(const std::filesystem::path& path) {
  const std::string bytes = read_file(path);
  Reader r{bytes, 0, path};
  const auto version = r.get<std::uint32_t>("the version");
  if (version != 1) throw file_error(path, "is a version " + std::to_string(version) + " morphable model; only version 1 (eos's sfm_shape_3448.bin) is read");
  SfmShapeModel m;
  const Eigen::MatrixXd mean = r.matrix("the mean");
  if (mean.cols() != 1 || mean.rows() % 3 != 0 || mean.rows() == 0) throw file_error(path, "the mean is not a 3N x 1 vector");
  const Eigen::Index n = mean.rows() / 3;
  m.mean = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(mean.data(), n, 3);
  m.basis = r.matrix("the basis");
  if (m.basis.rows() != mean.rows()) throw file_error(path, "the basis has " + std::to_string(m.basis.rows()) + " rows, the mean " + std::to_string(mean.rows()));
  const Eigen::MatrixXd ev = r.matrix("the eigenvalues");
  if (ev.cols() != 1 || ev.rows() != m.basis.cols()) throw file_error(path, "one eigenvalue per basis column is needed");
  m.eigenvalues = ev.col(0);
  const auto tri = r.get<std::uint64_t>("the triangle count");
  if (tri > 10'000'000 || r.at + tri * 12 > bytes.size()) throw file_error(path, "ends inside the triangles");
  m.F.resize(Eigen::Index(tri), 3);
  for (Eigen::Index t = 0; t < Eigen::Index(tri); ++t)
    for (int k = 0; k < 3; ++k) {
      const auto id = r.get<std::int32_t>("the triangles");
      if (id < 0 || id >= n) throw file_error(path, "triangle " + std::to_string(t) + " names vertex " + std::to_string(id) + " of " + std::to_string(n));
      m.F(t, k) = id;
    }
  // The colour model: empty in this file.
  for (const char* what : {"the colour mean", "the colour basis", "the colour eigenvalues"})
    if (r.matrix(what).size() != 0) throw file_error(path, "has a colour model, which this reader does not expect");
  if (r.get<std::uint64_t>("the colour triangle count") != 0) throw file_error(path, "has colour triangles, which this reader does not expect");
  const auto nuv = r.get<std::uint64_t>("the texture coordinate count");
  if (nuv != std::uint64_t(n) && nuv != 0) throw file_error(path, std::to_string(nuv) + " texture coordinates for " + std::to_string(n) + " vertices");
  m.uv.resize(Eigen::Index(nuv), 2);
  for (Eigen::Index i = 0; i < Eigen::Index(nuv); ++i)
    for (int k = 0; k < 2; ++k) m.uv(i, k) = r.get<double>("the texture coordinates");
  if (r.at != bytes.size()) throw file_error(path, std::to_string(bytes.size() - r.at) + " bytes after the model: not a version 1 file");
  return m;
}

std::vector<SfmBlendshape> read_sfm_blendshapes(const std::filesystem::path& path, Eigen::Index vertices) {
  const std::string bytes = read_file(path);
  Reader r{bytes, 0, path};
  const auto count = r.get<std::uint64_t>("the blendshape count");
  if (count > 1000) throw file_error(path, "claims " + std::to_string(count) + " blendshapes");
  std::vector<SfmBlendshape> out;
  for (std::uint64_t i = 0; i < count; ++i) {
    const auto len = r.get<std::uint64_t>("a blendshape name");
    if (len > 256 || r.at + len > bytes.size()) throw file_error(path, "ends inside a blendshape name");
    SfmBlendshape s;
    s.name = bytes.substr(r.at, len);
    r.at += len;
    const Eigen::MatrixXd v = r.matrix("a blendshape");
    if (v.cols() != 1 || v.rows() % 3 != 0) throw file_error(path, "blendshape \"" + s.name + "\" is not a 3N x 1 vector");
    const Eigen::Index n = v.rows() / 3;
    if (vertices > 0 && n != vertices)
      throw file_error(path, "blendshape \"" + s.name + "\" has " + std::to_string(n) + " vertices, the model " + std::to_string(vertices));
    s.D = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(v.data(), n, 3);
    out.push_back(std::move(s));
  }
  if (r.at != bytes.size()) throw file_error(path, "has bytes after its last blendshape");
  return out;
}

}  // namespace facerig::io
