// Offscreen OpenGL rendering through EGL (no window system): Mesa's software rasteriser on
// machines without a GPU, the GPU where there is one. Textured or coloured, lit meshes and
// line segments, multisampled, read back as an Image.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <string>

#include "core/image.h"
#include "core/mesh.h"

namespace facerig::render {

/// Where the camera looks from, in facerig's frame (+x the subject's left, +y up, +z out of
/// the face): front; left (the subject's left profile, camera on +x); right; three-quarter
/// (35 degrees towards the subject's left).
enum class View { front, left, right, three_quarter };

/// "front", "left", "right", "three-quarter"; throws naming the accepted ones.
View parse_view(const std::string& text);

/// "640x480" -> (640, 480); throws for zero, negative or absurd sizes (over 8192).
std::pair<int, int> parse_size(const std::string& text);

/// A pinhole camera: world -> clip is projection * view.
struct Camera {
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();
  Eigen::Matrix4f projection = Eigen::Matrix4f::Identity();
  Eigen::Vector3f eye = Eigen::Vector3f::Zero();
};

/// A camera that frames the axis-aligned box `box` (2 by 3: min row, max row) from `view`:
/// a 20-degree vertical field of view, as near as keeps all eight corners in the frame with
/// `margin` to spare (1.1: a tenth more than the tightest fit).
Camera frame_camera(const Eigen::Matrix<double, 2, 3>& box, View view, double aspect, double margin = 1.1);

/// What to draw besides the mesh: segments from A.row(i) to B.row(i) (#L by 3 each), one
/// colour for all, unlit.
struct Segments {
  Eigen::MatrixXd A, B;
  Eigen::Vector3f colour{0.85f, 0.1f, 0.1f};
};

struct DrawOptions {
  /// #V by 3 colours in [0,1] that replace the texture and vertex colours (a colour map);
  /// empty: the mesh's texture, else its vertex colours, else a skin grey.
  Eigen::MatrixXd colours;
  Eigen::Vector3f background{1, 1, 1};
};

/// One GL context with a multisampled framebuffer of a fixed size. Keep one for many frames
/// (a video): the mesh's topology, UVs and texture upload once per `set_mesh`, positions per
/// `draw`. Not thread-safe; one per thread.
class Renderer {
 public:
  /// Throws facerig::Error when no EGL/OpenGL 3.3 context can be made (with the EGL error).
  Renderer(int width, int height, int samples = 4);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  int width() const;
  int height() const;
  /// The GL_RENDERER string ("llvmpipe (LLVM 15.0.6, 256 bits)", a GPU's name, ...).
  std::string device() const;

  /// Topology, texture coordinates, texture and vertex colours of `mesh` (its V is the
  /// default shape for draw).
  void set_mesh(const Mesh& mesh);

  /// Renders the mesh set last with positions V (#V by 3; empty: the mesh's own), lit from
  /// the camera's side, plus `segments`; returns the RGB image, top row first.
  Image draw(const Camera& camera, const Eigen::MatrixXd& V = {}, const DrawOptions& options = {},
             const Segments* segments = nullptr);

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace facerig::render
