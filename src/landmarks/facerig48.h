// The facerig-48 landmark convention (shared/design/landmarks-48.md): names, order,
// the landmark JSON file, and its checks.
#pragma once
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace facerig::geometry {
class MeshQuery;
}

namespace facerig::landmarks {

inline constexpr int kCount = 48;
inline constexpr int kContourCount = 14;  // outer loop: points 0..13
inline constexpr int kMouthCount = 8;     // inner loop: points 14..21

/// The 48 names in convention order.
const std::array<std::string_view, kCount>& names();

/// Index of a name in the convention, -1 when unknown.
int index_of(std::string_view name);

/// Whether landmark k is a point of the open skin (forehead, temples, brows, nose bridge,
/// cheeks, mentolabial fold) rather than of an edge the face shows or hides: the silhouette
/// (contour, chin), the lips, the eyelids and eye corners, the nostrils and the nose tip's
/// outline. An annotator clicks a surface point on the same skin in every capture; an edge
/// point is where the skin turns out of view, often the last point the scanner saw.
bool on_open_skin(int k);

/// The 48 points in convention order, in the mesh's coordinates and units.
struct Landmarks {
  Eigen::Matrix<double, kCount, 3> P = Eigen::Matrix<double, kCount, 3>::Zero();
  Eigen::RowVector3d operator[](int i) const { return P.row(i); }
};

/// Face size h = |nose_bridge - chin| (iBUG 28 to 9), the unit of every tolerance.
double face_size(const Landmarks& landmarks);

/// The landmarks of a mesh in template topology: its first 48 vertices (vertex i is
/// landmark i). V #V by 3, #V >= 48.
Landmarks template_landmarks(const Eigen::MatrixXd& V);

/// The face's frame from its landmarks (landmarks-48.md): rows x (eye_outer_r to eye_outer_l,
/// the subject's left), y (chin to nose_bridge, made orthogonal to x), z = x cross y (out of
/// the face); orthonormal.
Eigen::Matrix3d face_axes(const Landmarks& landmarks);

/// The same frame from its four points (iBUG 37, 46, 28 and 9): the one construction of the
/// face frame, for the 48 points, iBUG-68 points and a face model's layout alike.
Eigen::Matrix3d face_axes(const Eigen::Vector3d& eye_outer_r, const Eigen::Vector3d& eye_outer_l,
                          const Eigen::Vector3d& nose_bridge, const Eigen::Vector3d& chin);

/// Parses a landmark file's text. A missing, repeated or unknown name, a point that is
/// not 3 finite numbers, or another convention is refused naming the point.
Landmarks parse_landmarks(std::string_view json_text, const std::string& source);

/// Reads a landmark file (parse_landmarks on its text).
Landmarks read_landmarks(const std::filesystem::path& path);

/// {"convention": "facerig-48", "landmarks": {...}} with `extra` keys merged in.
nlohmann::ordered_json landmarks_to_json(const Landmarks& landmarks,
                                         const nlohmann::json& extra = nlohmann::json::object());

/// Writes a landmark file atomically.
void write_landmarks(const std::filesystem::path& path, const Landmarks& landmarks,
                     const nlohmann::json& extra = nlohmann::json::object());

/// Landmarks from vertex ids of a mesh (subject entries' "landmark_vertices").
/// V #V by 3. Every one of the 48 names must be present and each id in range.
Landmarks landmarks_from_vertices(const nlohmann::json& name_to_vertex, const Eigen::MatrixXd& V,
                                  const std::string& source);

/// Throws when a landmark lies farther than `fraction` * h from the surface, naming the
/// point and its distance (conventions.md: "off the scan" is 0.05 h).
void check_on_surface(const Landmarks& landmarks, const geometry::MeshQuery& surface,
                      const std::string& source, double fraction = 0.05);

}  // namespace facerig::landmarks
