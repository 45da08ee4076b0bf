#include "render/renderer.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "core/error.h"
#include "rig/mouth_interior.h"
#include "core/text.h"

namespace facerig::render {

View parse_view(const std::string& text) {
  if (text == "front") return View::front;
  if (text == "left") return View::left;
  if (text == "right") return View::right;
  if (text == "three-quarter" || text == "three_quarter") return View::three_quarter;
  throw Error("unknown view \"" + text + "\": use front, left, right or three-quarter");
}

std::pair<int, int> parse_size(const std::string& text) {
  const auto x = text.find('x');
  int w = 0, h = 0;
  if (x == std::string::npos || !parse_number(std::string_view(text).substr(0, x), w) ||
      !parse_number(std::string_view(text).substr(x + 1), h))
    throw Error("size \"" + text + "\": give WIDTHxHEIGHT, e.g. 640x480");
  if (w <= 0 || h <= 0 || w > 8192 || h > 8192)
    throw Error("size \"" + text + "\": width and height must be 1 to 8192 pixels");
  return {w, h};
}

Camera frame_camera(const Eigen::Matrix<double, 2, 3>& box, View view, double aspect, double margin) {
  if (!(aspect > 0)) throw Error("render: the frame's aspect ratio must be positive");
  const Eigen::Vector3f c = (0.5 * (box.row(0) + box.row(1))).transpose().cast<float>();
  const float r = float(0.5 * (box.row(1) - box.row(0)).norm());  // bounds the depth range
  float yaw = 0;  // about +y, from +z towards +x (the subject's left)
  switch (view) {
    case View::front: yaw = 0; break;
    case View::left: yaw = 90; break;
    case View::right: yaw = -90; break;
    case View::three_quarter: yaw = 35; break;
  }
  const float a = yaw * float(std::numbers::pi) / 180.0f;
  const Eigen::Vector3f dir(std::sin(a), 0, std::cos(a));  // from the centre towards the eye
  const float fov_y = 20.0f * float(std::numbers::pi) / 180.0f;
  const float half = std::tan(fov_y / 2);
  const Eigen::Vector3f s = (-dir).cross(Eigen::Vector3f::UnitY()).normalized();  // screen right
  const Eigen::Vector3f u = s.cross(-dir);                                        // screen up
  // The nearest distance at which all eight corners of the box fit in the frame.
  float dist = 0;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3f p(float(box((k >> 0) & 1, 0)), float(box((k >> 1) & 1, 1)), float(box((k >> 2) & 1, 2)));
    const Eigen::Vector3f d = p - c;
    const float need = std::max(std::abs(d.dot(s)) / (half * float(aspect)), std::abs(d.dot(u)) / half);
    dist = std::max(dist, d.dot(dir) + need * float(margin));
  }
  dist = std::max(dist, r * 1e-3f + 1e-6f);
  Camera cam;
  cam.eye = c + dir * dist;
  const Eigen::Vector3f f = -dir;  // looking direction
  cam.view << s.x(), s.y(), s.z(), -s.dot(cam.eye), u.x(), u.y(), u.z(), -u.dot(cam.eye), -f.x(), -f.y(), -f.z(),
      f.dot(cam.eye), 0, 0, 0, 1;
  const float n = std::max(dist - 2 * r, dist * 0.05f), fa = dist + 2 * r;
  const float t = 1.0f / half;
  cam.projection << t / float(aspect), 0, 0, 0, 0, t, 0, 0, 0, 0, (fa + n) / (n - fa), 2 * fa * n / (n - fa), 0, 0, -1, 0;
  return cam;
}

namespace {

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec3 a_col;
uniform mat4 u_view;
uniform mat4 u_proj;
out vec3 v_nrm;
out vec3 v_pos;
out vec2 v_uv;
out vec3 v_col;
void main() {
  vec4 p = u_view * vec4(a_pos, 1.0);
  gl_Position = u_proj * p;
  v_pos = p.xyz;
  v_nrm = mat3(u_view) * a_nrm;
  v_uv = a_uv;
  v_col = a_col;
}
)";

// Lights ride with the camera, so every view is lit alike: a key light above and right of
// the camera, a weaker fill from the left, ambient, and a faint highlight. Two-sided.
const char* kFragmentShader = R"(#version 330 core
in vec3 v_nrm;
in vec3 v_pos;
in vec2 v_uv;
in vec3 v_col;
uniform int u_mode;  // 0 textured, 1 coloured, 2 unlit colour
uniform sampler2D u_tex;
out vec4 o_col;
void main() {
  if (u_mode == 2) { o_col = vec4(v_col, 1.0); return; }
  vec3 albedo = u_mode == 0 ? texture(u_tex, v_uv).rgb : v_col;
  vec3 n = normalize(v_nrm);
  vec3 e = normalize(-v_pos);
  if (dot(n, e) < 0.0) n = -n;
  vec3 l1 = normalize(vec3(0.35, 0.45, 1.0));
  vec3 l2 = normalize(vec3(-0.7, 0.1, 0.5));
  float d = 0.8 * max(dot(n, l1), 0.0) + 0.25 * max(dot(n, l2), 0.0);
  float s = pow(max(dot(n, normalize(l1 + e)), 0.0), 40.0) * 0.08;
  o_col = vec4(clamp(albedo * (0.22 + 0.85 * d) + vec3(s), 0.0, 1.0), 1.0);
}
)";

std::string egl_error() {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04x", unsigned(eglGetError()));
  return buf;
}

GLuint compile(GLenum type, const char* src) {
  const GLuint sh = glCreateShader(type);
  glShaderSource(sh, 1, &src, nullptr);
  glCompileShader(sh);
  GLint ok = 0;
  glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(sh, sizeof log, nullptr, log);
    throw Error(std::string("render: shader does not compile: ") + log);
  }
  return sh;
}

EGLDisplay open_display() {
  // Mesa without a window system or /dev/dri: the surfaceless platform.
  if (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr)) return d;
  }
  // A GPU driver (NVIDIA's EGL): the first device.
  if (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_platform_device")) {
    EGLDeviceEXT devices[4];
    EGLint n = 0;
    if (eglQueryDevicesEXT(4, devices, &n) && n > 0) {
      EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[0], nullptr);
      if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr)) return d;
    }
  }
  EGLDisplay d = eglGetDisplay(EGL_DEFAULT_DISPLAY);
  if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr)) return d;
  throw Error("render: no EGL display (EGL error " + egl_error() +
              "); install Mesa's EGL (libegl-mesa0 libgl1-mesa-dri: tools/setup.sh does)");
}

}  // namespace

struct Renderer::State {
  int width = 0, height = 0;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  GLuint fbo_ms = 0, colour_ms = 0, depth_ms = 0, fbo = 0, colour = 0;
  GLuint program = 0, vao = 0, buffers[4] = {0, 0, 0, 0}, texture = 0;
  GLuint line_vao = 0, line_buffer = 0;
  GLint u_view = -1, u_proj = -1, u_mode = -1, u_tex = -1;
  Eigen::MatrixXi F;
  Eigen::MatrixXd V;             // default positions
  std::vector<float> corner_uv;  // per triangle corner
  Eigen::MatrixXd vertex_colours;
  bool textured = false;
  std::optional<rig::MouthInterior> mouth;  // faces in template topology: drawn behind the lips

  void make_current() const { eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context); }
};

Renderer::Renderer(int width, int height, int samples) : s_(std::make_unique<State>()) {
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192)
    throw Error("render: size " + std::to_string(width) + "x" + std::to_string(height) + " is not 1 to 8192 pixels a side");
  s_->width = width;
  s_->height = height;
  s_->display = open_display();
  if (!eglBindAPI(EGL_OPENGL_API)) throw Error("render: EGL has no desktop OpenGL (EGL error " + egl_error() + ")");
  const EGLint config_attr[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint n = 0;
  if (!eglChooseConfig(s_->display, config_attr, &config, 1, &n) || n == 0) config = nullptr;
  const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                             EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  s_->context = eglCreateContext(s_->display, config ? config : EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, ctx_attr);
  if (s_->context == EGL_NO_CONTEXT)
    throw Error("render: cannot create an OpenGL 3.3 core context (EGL error " + egl_error() + ")");
  if (!eglMakeCurrent(s_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, s_->context))
    throw Error("render: cannot make the context current without a surface (EGL error " + egl_error() + ")");

  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples = std::clamp(samples, 0, max_samples);
  glGenFramebuffers(1, &s_->fbo_ms);
  glGenRenderbuffers(1, &s_->colour_ms);
  glGenRenderbuffers(1, &s_->depth_ms);
  glBindFramebuffer(GL_FRAMEBUFFER, s_->fbo_ms);
  glBindRenderbuffer(GL_RENDERBUFFER, s_->colour_ms);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, s_->colour_ms);
  glBindRenderbuffer(GL_RENDERBUFFER, s_->depth_ms);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, s_->depth_ms);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error("render: the multisampled framebuffer is incomplete");
  glGenFramebuffers(1, &s_->fbo);
  glGenRenderbuffers(1, &s_->colour);
  glBindFramebuffer(GL_FRAMEBUFFER, s_->fbo);
  glBindRenderbuffer(GL_RENDERBUFFER, s_->colour);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, s_->colour);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error("render: the read-back framebuffer is incomplete");

  const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader), fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
  s_->program = glCreateProgram();
  glAttachShader(s_->program, vs);
  glAttachShader(s_->program, fs);
  glLinkProgram(s_->program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(s_->program, GL_LINK_STATUS, &ok);
  if (!ok) throw Error("render: shader program does not link");
  s_->u_view = glGetUniformLocation(s_->program, "u_view");
  s_->u_proj = glGetUniformLocation(s_->program, "u_proj");
  s_->u_mode = glGetUniformLocation(s_->program, "u_mode");
  s_->u_tex = glGetUniformLocation(s_->program, "u_tex");
  glGenVertexArrays(1, &s_->vao);
  glGenBuffers(4, s_->buffers);
  glGenVertexArrays(1, &s_->line_vao);
  glGenBuffers(1, &s_->line_buffer);
  glGenTextures(1, &s_->texture);
}

Renderer::~Renderer() {
  if (!s_ || s_->context == EGL_NO_CONTEXT) {
    if (s_ && s_->display != EGL_NO_DISPLAY) eglTerminate(s_->display);
    return;
  }
  s_->make_current();
  glDeleteTextures(1, &s_->texture);
  glDeleteBuffers(4, s_->buffers);
  glDeleteBuffers(1, &s_->line_buffer);
  glDeleteVertexArrays(1, &s_->vao);
  glDeleteVertexArrays(1, &s_->line_vao);
  glDeleteProgram(s_->program);
  glDeleteRenderbuffers(1, &s_->colour_ms);
  glDeleteRenderbuffers(1, &s_->depth_ms);
  glDeleteRenderbuffers(1, &s_->colour);
  glDeleteFramebuffers(1, &s_->fbo_ms);
  glDeleteFramebuffers(1, &s_->fbo);
  eglMakeCurrent(s_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(s_->display, s_->context);
  // The display is shared by every context of the process; leave it initialised.
}

int Renderer::width() const { return s_->width; }
int Renderer::height() const { return s_->height; }

std::string Renderer::device() const {
  s_->make_current();
  const auto* r = glGetString(GL_RENDERER);
  return r ? reinterpret_cast<const char*>(r) : "unknown";
}

void Renderer::set_mesh(const Mesh& mesh) {
  if (mesh.F.rows() == 0) throw Error("render: the mesh has no triangles");
  s_->make_current();
  s_->F = mesh.F;
  s_->V = mesh.V;
  s_->vertex_colours = mesh.VC;
  s_->textured = !mesh.texture.empty() && mesh.has_uv();
  // A face in template topology gets its mouth interior (an open mouth showed the background).
  s_->mouth.reset();
  if (rig::has_mouth_opening(mesh)) s_->mouth = rig::mouth_interior(mesh);
  const Eigen::Index pocket = s_->mouth ? s_->mouth->F.rows() : 0;
  s_->corner_uv.assign(std::size_t(mesh.F.rows() + pocket) * 6, 0.0f);
  if (s_->textured) {
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
      for (int c = 0; c < 3; ++c) {
        const Eigen::Index t = mesh.FTC.rows() == mesh.F.rows() ? mesh.FTC(f, c) : mesh.F(f, c);
        s_->corner_uv[std::size_t(f * 6 + c * 2)] = float(mesh.TC(t, 0));
        s_->corner_uv[std::size_t(f * 6 + c * 2 + 1)] = float(1.0 - mesh.TC(t, 1));  // v up; rows top first
      }
    const Image& im = mesh.texture;
    std::vector<std::uint8_t> rgba(std::size_t(im.width) * std::size_t(im.height) * 4);
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x) {
        const std::uint8_t* p = im.at(x, y);
        std::uint8_t* q = rgba.data() + (std::size_t(y) * std::size_t(im.width) + std::size_t(x)) * 4;
        q[0] = p[0];
        q[1] = im.channels >= 3 ? p[1] : p[0];
        q[2] = im.channels >= 3 ? p[2] : p[0];
        q[3] = 255;
      }
    glBindTexture(GL_TEXTURE_2D, s_->texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, im.width, im.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  glBindVertexArray(s_->vao);
  glBindBuffer(GL_ARRAY_BUFFER, s_->buffers[2]);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(s_->corner_uv.size() * sizeof(float)), s_->corner_uv.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(2);
}

Image Renderer::draw(const Camera& camera, const Eigen::MatrixXd& V_in, const DrawOptions& o,
                     const Segments* segments) {
  if (s_->F.rows() == 0) throw Error("render: draw before set_mesh");
  const Eigen::MatrixXd& V = V_in.rows() ? V_in : s_->V;
  if (V.rows() != s_->V.rows() || V.cols() != 3)
    throw Error("render: " + std::to_string(V.rows()) + " positions for a mesh of " + std::to_string(s_->V.rows()));
  if (o.colours.rows() && o.colours.rows() != V.rows()) throw Error("render: one colour per vertex is needed");
  s_->make_current();
  const Eigen::MatrixXd N = vertex_normals(V, s_->F);
  const std::size_t corners = std::size_t(s_->F.rows()) * 3;
  const std::size_t pocket = s_->mouth ? std::size_t(s_->mouth->F.rows()) * 3 : 0;
  std::vector<float> pos((corners + pocket) * 3), nrm((corners + pocket) * 3), col((corners + pocket) * 3);
  const Eigen::MatrixXd& C = o.colours.rows() ? o.colours : s_->vertex_colours;
  const int mode = o.colours.rows() ? 1 : (s_->textured ? 0 : 1);
  for (Eigen::Index f = 0; f < s_->F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const Eigen::Index v = s_->F(f, c);
      const std::size_t k = std::size_t(f * 3 + c) * 3;
      for (int d = 0; d < 3; ++d) {
        pos[k + std::size_t(d)] = float(V(v, d));
        nrm[k + std::size_t(d)] = float(N(v, d));
        // Without colours: a light skin grey.
        col[k + std::size_t(d)] = C.rows() ? float(C(v, d)) : (d == 0 ? 0.78f : d == 1 ? 0.70f : 0.66f);
      }
    }
  if (s_->mouth) {  // after the face's corners, in its own colour
    const Eigen::MatrixXd P = rig::place_mouth_interior(*s_->mouth, V);
    const Eigen::MatrixXd NP = vertex_normals(P, s_->mouth->F);
    for (Eigen::Index f = 0; f < s_->mouth->F.rows(); ++f)
      for (int c = 0; c < 3; ++c) {
        const Eigen::Index v = s_->mouth->F(f, c);
        const std::size_t k = corners * 3 + std::size_t(f * 3 + c) * 3;
        for (int d = 0; d < 3; ++d) {
          pos[k + std::size_t(d)] = float(P(v, d));
          nrm[k + std::size_t(d)] = float(NP(v, d));
          col[k + std::size_t(d)] = float(s_->mouth->colour(d));
        }
      }
  }
  glBindVertexArray(s_->vao);
  const std::vector<float>* data[4] = {&pos, &nrm, nullptr, &col};
  for (int a : {0, 1, 3}) {
    glBindBuffer(GL_ARRAY_BUFFER, s_->buffers[a]);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(data[a]->size() * sizeof(float)), data[a]->data(), GL_STREAM_DRAW);
    glVertexAttribPointer(GLuint(a), 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(GLuint(a));
  }

  glBindFramebuffer(GL_FRAMEBUFFER, s_->fbo_ms);
  glViewport(0, 0, s_->width, s_->height);
  glClearColor(o.background.x(), o.background.y(), o.background.z(), 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_MULTISAMPLE);
  glDisable(GL_CULL_FACE);
  glUseProgram(s_->program);
  glUniformMatrix4fv(s_->u_view, 1, GL_FALSE, camera.view.data());
  glUniformMatrix4fv(s_->u_proj, 1, GL_FALSE, camera.projection.data());
  glUniform1i(s_->u_mode, mode);
  glUniform1i(s_->u_tex, 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, s_->texture);
  // Push the surface back a little so segments lying on it stay visible.
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0f, 1.0f);
  glDrawArrays(GL_TRIANGLES, 0, GLsizei(corners));
  if (pocket) {
    glUniform1i(s_->u_mode, 1);
    glDrawArrays(GL_TRIANGLES, GLint(corners), GLsizei(pocket));
  }
  glDisable(GL_POLYGON_OFFSET_FILL);

  if (segments && segments->A.rows()) {
    if (segments->B.rows() != segments->A.rows()) throw Error("render: segments need as many ends as starts");
    std::vector<float> lines(std::size_t(segments->A.rows()) * 6);
    for (Eigen::Index i = 0; i < segments->A.rows(); ++i)
      for (int d = 0; d < 3; ++d) {
        lines[std::size_t(i * 6 + d)] = float(segments->A(i, d));
        lines[std::size_t(i * 6 + 3 + d)] = float(segments->B(i, d));
      }
    glBindVertexArray(s_->line_vao);
    glBindBuffer(GL_ARRAY_BUFFER, s_->line_buffer);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(lines.size() * sizeof(float)), lines.data(), GL_STREAM_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(0);
    glDisableVertexAttribArray(3);
    glVertexAttrib3f(3, segments->colour.x(), segments->colour.y(), segments->colour.z());
    glUniform1i(s_->u_mode, 2);
    glDrawArrays(GL_LINES, 0, GLsizei(segments->A.rows() * 2));
  }

  glBindFramebuffer(GL_READ_FRAMEBUFFER, s_->fbo_ms);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, s_->fbo);
  glBlitFramebuffer(0, 0, s_->width, s_->height, 0, 0, s_->width, s_->height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, s_->fbo);
  std::vector<std::uint8_t> rgba(std::size_t(s_->width) * std::size_t(s_->height) * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, s_->width, s_->height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  if (const GLenum err = glGetError(); err != GL_NO_ERROR)
    throw Error("render: OpenGL error " + std::to_string(unsigned(err)));
  Image out;
  out.width = s_->width;
  out.height = s_->height;
  out.channels = 3;
  out.pixels.resize(std::size_t(out.width) * std::size_t(out.height) * 3);
  for (int y = 0; y < out.height; ++y)  // GL's first row is the bottom one
    for (int x = 0; x < out.width; ++x) {
      const std::uint8_t* p = rgba.data() + (std::size_t(out.height - 1 - y) * std::size_t(out.width) + std::size_t(x)) * 4;
      std::uint8_t* q = out.at(x, y);
      q[0] = p[0];
      q[1] = p[1];
      q[2] = p[2];
    }
  return out;
}

}  // namespace facerig::render
