// facerig studio's server: the page (web/studio/) and a JSON API over the same library calls
// the CLI makes. The workspace is the only folder it reads or writes:
//   rigs/       the rigs it was started with
//   out/        faces made here: <rig>-on-<scan>.glb (transfer), <rig>-caricature-<F>.glb
//   uploads/    scans, each one GLB (mesh and texture together; the server converts PLY, OBJ
//               and GLB alike, so the page reads one format) with <stem>.landmarks.json beside
//               it when they came along; a name already taken gets -2, -3 (never overwritten)
//   landmarks/  files placed with the landmark tool, <scan stem>.landmarks.json
//   speech/     the last kSpeechKept utterances (WAV, viseme track, GLB); older ones deleted
//               (uploads/ also keeps recorded voices, .wav .flac .ogg, as sent)
// Errors reach the page in plain words: workspace paths as AREA/NAME, no other path of this
// machine, no command-line options.
#include "app/studio.h"

#include <nlohmann/json.hpp>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <regex>
#include <thread>

#include "app/inputs.h"
#include "app/output.h"
#include "app/verbs.h"
#include "caricature/caricature.h"
#include "core/error.h"
#include "core/files.h"
#include "core/image.h"
#include "geometry/mesh_query.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "landmarks/facerig48.h"
#include "rig/mouth_interior.h"
#include "speech/audio.h"
#include "rig/rig.h"

// Last: it pulls in system headers whose macros clash with Eigen's templates.
#include <httplib.h>

namespace fs = std::filesystem;
using nlohmann::json;

namespace facerig::app {

namespace {

// An HTTP error with its message, turned into {"error": message} by the handler wrapper.
struct HttpError {
  int status;
  std::string message;
};

const std::vector<std::string> kAreas = {"rigs", "out", "uploads", "landmarks", "speech"};
const std::vector<std::string> kMeshTypes = {".ply", ".obj", ".glb"};
const std::vector<std::string> kImageTypes = {".png", ".jpg", ".jpeg"};
const std::vector<std::string> kSoundTypes = {".wav", ".flac", ".ogg"};
constexpr std::size_t kSpeechKept = 24;  // utterances kept in speech/ (a page plays one at a time)

bool one_of(const std::string& ext, const std::vector<std::string>& list) {
  return std::find(list.begin(), list.end(), ext) != list.end();
}

using Clock = std::chrono::steady_clock;

struct Studio {
  fs::path root;
  std::size_t max_upload_mb = 64;
  std::mutex work;  // one job at a time: espeak-ng and the renderer keep global state
  std::atomic<int> counter{0};
  std::optional<AverageFace> average;
  // What the server is doing now, for the page's progress line.
  std::mutex job_mutex;
  std::string job;
  Clock::time_point job_started;

  // "area/name" (from the page) -> a path inside the workspace, or an HTTP error.
  fs::path resolve(const std::string& ref, bool must_exist = true) const {
    const auto slash = ref.find('/');
    if (slash == std::string::npos) throw HttpError{400, "'" + ref + "': give AREA/NAME, e.g. rigs/face.glb"};
    const std::string area = ref.substr(0, slash), name = ref.substr(slash + 1);
    if (!one_of(area, kAreas)) throw HttpError{400, "'" + area + "' is not a workspace area (rigs, out, uploads, landmarks, speech)"};
    if (!is_plain_file_name(name)) throw HttpError{400, "'" + name + "' is not an allowed file name (letters, digits, . _ -; no folders)"};
    const fs::path p = root / area / name;
    if (must_exist && !fs::is_regular_file(p)) throw HttpError{404, "there is no " + area + "/" + name + " in the workspace"};
    return p;
  }
  static std::string url(const std::string& area, const std::string& name) { return "/api/files/" + area + "/" + name; }

  // The .glb files of an area that the studio can serve, in natural order.
  std::vector<std::string> glb_names(const std::string& area) const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(root / area))
      if (e.path().extension() == ".glb" && is_plain_file_name(e.path().filename().string())) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end(), [](const std::string& x, const std::string& y) { return natural_less(x, y); });
    return names;
  }

  // A scan's own landmark file, "AREA/STEM.landmarks.json": placed with the landmark tool
  // (landmarks/), else uploaded with the scan (uploads/); "" when it has none.
  std::string landmarks_of(const std::string& scan_stem) const {
    for (const char* area : {"landmarks", "uploads"})
      if (fs::exists(root / area / (scan_stem + ".landmarks.json"))) return std::string(area) + "/" + scan_stem + ".landmarks.json";
    return "";
  }
};

// Holds the studio's one job slot while a request computes, and says what it is doing.
class Job {
 public:
  Job(Studio& st, std::string what) : st_(st), lock_(st.work) {
    std::lock_guard g(st_.job_mutex);
    st_.job = std::move(what);
    st_.job_started = Clock::now();
  }
  ~Job() {
    std::lock_guard g(st_.job_mutex);
    st_.job.clear();
  }
  Job(const Job&) = delete;
  Job& operator=(const Job&) = delete;

 private:
  Studio& st_;
  std::lock_guard<std::mutex> lock_;
};

// A folder for one request's incoming files, removed with everything in it when the request
// ends, however it ends.
struct Incoming {
  fs::path dir;
  Incoming(const Studio& st, int id) : dir(st.root / ".incoming" / std::to_string(id)) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Incoming() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

// A library or server message made readable on the page: workspace files as AREA/NAME,
// other paths of this machine as their file name, the CLI's options as what the page offers.
std::string plain_words(std::string m, const fs::path& root) {
  for (const std::string& prefix : {root.string() + "/", root.string()}) {
    for (auto at = m.find(prefix); at != std::string::npos; at = m.find(prefix, at)) m.erase(at, prefix.size());
  }
  static const std::vector<std::pair<std::regex, std::string>> rules = {
      {std::regex("\\.incoming/[0-9]+/"), ""},
      {std::regex("(^|[\\s'\"(=])/(?:[^\\s'\"():,;]+/)*([^\\s'\"():,;/]+)"), "$1$2"},
      {std::regex("give the scan's landmarks with --landmarks"),
       "it has no landmarks yet: upload its landmark file together with the scan, or place the 48 points with the Landmarks tool"},
      {std::regex(",? or pass --accept-unsure"), ""},
      {std::regex("give the file with --landmarks"), "upload a landmark file with the scan"},
      {std::regex("for --expression"), "for the expression"},
      {std::regex("\\s*\\([^()]*--[a-z][^()]*\\)"), ""},
      {std::regex(" --([a-z][a-z-]*)"), " the $1 setting"},
  };
  for (const auto& [re, with] : rules) m = std::regex_replace(m, re, with);
  return m;
}

json body_json(const httplib::Request& q) {
  json j = json::parse(q.body, nullptr, false);
  if (j.is_discarded()) throw HttpError{400, "malformed JSON in the request body"};
  if (!j.is_object()) throw HttpError{400, "the request body must be a JSON object"};
  return j;
}

std::string field(const json& j, const std::string& key) {
  if (!j.contains(key) || !j[key].is_string()) throw HttpError{400, "missing string field \"" + key + "\""};
  return j[key].get<std::string>();
}

void send_json(httplib::Response& r, const json& j, int status = 200) {
  r.status = status;
  r.set_content(j.dump(), "application/json");
}

// The stem of a workspace file as a name part: "uploads/lee-2.glb" -> "lee-2".
std::string stem_of(const fs::path& p) {
  std::string s = p.filename().string();
  for (const char* ext : {".landmarks.json", ".visemes.json"})
    if (s.size() > std::strlen(ext) && s.ends_with(ext)) return s.substr(0, s.size() - std::strlen(ext));
  return p.stem().string();
}

// Keeps the newest `keep` utterances in speech/ (each is STEM.wav, STEM.visemes.json, STEM.glb).
void prune_speech(const fs::path& dir, std::size_t keep) {
  std::map<std::string, fs::file_time_type> newest;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string s = e.path().filename().string();
    const std::string stem = s.substr(0, s.find('.'));
    const auto t = e.last_write_time();
    if (!newest.count(stem) || newest[stem] < t) newest[stem] = t;
  }
  if (newest.size() <= keep) return;
  std::vector<std::pair<fs::file_time_type, std::string>> order;
  for (const auto& [stem, t] : newest) order.emplace_back(t, stem);
  std::sort(order.begin(), order.end());
  for (std::size_t i = 0; i + keep < order.size(); ++i)
    for (const char* ext : {".wav", ".visemes.json", ".glb", ".mp4"}) fs::remove(dir / (order[i].second + ext));
}

// Every handler: HTTP errors and facerig errors become JSON messages in plain words.
httplib::Server::Handler guarded(const Studio& st, std::function<void(const httplib::Request&, httplib::Response&)> f) {
  return [&st, f = std::move(f)](const httplib::Request& q, httplib::Response& r) {
    try {
      f(q, r);
    } catch (const HttpError& e) {
      send_json(r, {{"error", plain_words(e.message, st.root)}}, e.status);
    } catch (const Error& e) {
      send_json(r, {{"error", plain_words(e.what(), st.root)}}, 422);
    } catch (const std::exception& e) {
      send_json(r, {{"error", "the studio failed: " + plain_words(e.what(), st.root)}}, 500);
    }
  };
}

fs::path default_under_source(const char* sub) { return fs::path(FACERIG_SOURCE_DIR) / sub; }

// POST /api/upload: a scan (with its texture and landmark file, when sent along) becomes
// uploads/<stem>.glb (+ <stem>.landmarks.json); a lone landmark file or image is kept as sent,
// under a name not yet taken.
json upload(Studio& st, const httplib::Request& q) {
  if (!q.is_multipart_form_data() || !q.has_file("file"))
    throw HttpError{400, "send the file as multipart/form-data in a field named \"file\""};
  const auto part = [&](const char* key) -> std::optional<httplib::MultipartFormData> {
    if (!q.has_file(key)) return std::nullopt;
    auto f = q.get_file_value(key);
    const std::string name = fs::path(f.filename).filename().string();
    if (!is_plain_file_name(name)) throw HttpError{400, "'" + f.filename + "' is not an allowed file name (letters, digits, . _ -)"};
    if (f.content.empty()) throw HttpError{400, "'" + name + "' is empty"};
    f.filename = name;
    return f;
  };
  const auto file = *part("file");
  const auto texture = part("texture");
  const auto marks = part("landmarks");
  const std::string ext = extension_of(file.filename);
  if (!one_of(ext, kMeshTypes) && !one_of(ext, kImageTypes) && !one_of(ext, kSoundTypes) && ext != ".json")
    throw HttpError{415, "'" + file.filename + "': the studio takes scans (.ply .obj .glb), landmark files (.json), images (.png .jpg) and recordings (.wav .flac .ogg)"};
  if (texture && !one_of(extension_of(texture->filename), kImageTypes))
    throw HttpError{415, "'" + texture->filename + "': a texture must be a .png or .jpg image"};
  if (marks && extension_of(marks->filename) != ".json")
    throw HttpError{415, "'" + marks->filename + "': a landmark file is .json"};
  if ((texture || marks) && !one_of(ext, kMeshTypes))
    throw HttpError{400, "a texture or landmark file goes with a scan (.ply .obj .glb)"};

  Job job(st, "reading " + file.filename);
  const fs::path uploads = st.root / "uploads";
  const std::string stem = plain_stem(fs::path(file.filename).stem().string());
  if (!one_of(ext, kMeshTypes)) {
    const std::string name = unused_stem(uploads, stem, {ext}) + ext;
    if (ext == ".json") landmarks::parse_landmarks(file.content, file.filename);  // refuse a broken file now
    write_file_atomically(uploads / name, file.content);
    json answer = {{"ref", "uploads/" + name}, {"url", Studio::url("uploads", name)}, {"name", file.filename}, {"bytes", file.content.size()}};
    if (one_of(ext, kSoundTypes)) {  // a recording: refused now if it is not one (the file goes again)
      try {
        answer["seconds"] = speech::read_audio(uploads / name).duration();
      } catch (...) {
        fs::remove(uploads / name);
        throw HttpError{422, "'" + file.filename + "' is not a recording the studio can read (WAV, FLAC or Ogg)"};
      }
    }
    return answer;
  }
  // The scan, read from a folder of its own with the texture it names beside it.
  Incoming in(st, ++st.counter);
  write_file_atomically(in.dir / file.filename, file.content);
  if (texture) write_file_atomically(in.dir / texture->filename, texture->content);
  Mesh mesh = read_mesh_in_units(in.dir / file.filename);
  if (texture) {
    if (!mesh.has_uv())
      throw HttpError{422, "'" + file.filename + "' has no texture coordinates, so the texture " + texture->filename + " cannot be put on it"};
    mesh.texture = read_image(in.dir / texture->filename);
  }
  std::optional<landmarks::Landmarks> lm;
  if (marks) {
    lm = landmarks::parse_landmarks(marks->content, marks->filename);
    landmarks::check_on_surface(*lm, geometry::MeshQuery(mesh.V, mesh.F), marks->filename + " on " + file.filename);
  }
  const std::string name = unused_stem(uploads, stem, {".glb", ".landmarks.json"});
  io::write_glb(uploads / (name + ".glb"), mesh, {{"uploaded_as", file.filename}});
  json answer = {{"ref", "uploads/" + name + ".glb"}, {"url", Studio::url("uploads", name + ".glb")}, {"name", file.filename},
                 {"units", mesh.units}, {"metres_per_unit", metres_per_unit(mesh.units)}, {"vertices", mesh.V.rows()},
                 {"triangles", mesh.F.rows()}, {"textured", !mesh.texture.empty()}, {"bytes", file.content.size()},
                 {"landmarks", nullptr}};
  if (lm) {
    landmarks::write_landmarks(uploads / (name + ".landmarks.json"), *lm, {{"mesh", name + ".glb"}, {"uploaded_as", marks->filename}});
    answer["landmarks"] = "uploads/" + name + ".landmarks.json";
  }
  return answer;
}

}  // namespace

int run_studio(const StudioArgs& a) {
  if (a.port < 0 || a.port > 65535)
    throw Error("studio: --port " + std::to_string(a.port) + " is not a TCP port (1 to 65535, or 0 for any free one)");
  Studio st;
  st.root = fs::absolute(a.workspace);
  st.max_upload_mb = a.max_upload_mb;
  for (const auto& area : kAreas) fs::create_directories(st.root / area);
  fs::remove_all(st.root / ".incoming");  // left by a studio that was killed mid-upload
  const fs::path web = a.web.empty() ? default_under_source("web/studio") : a.web;
  const fs::path three = a.three.empty() ? default_under_source("tools/js/node_modules/three") : a.three;
  if (!fs::exists(web / "index.html")) throw file_error(web, "has no index.html (the studio's page; give --web DIR)");
  if (!fs::exists(three / "build/three.module.js"))
    throw file_error(three, "has no build/three.module.js: run tools/setup.sh (npm installs three.js) or give --three DIR");
  for (const auto& r : a.rigs) {
    if (!fs::is_regular_file(r)) throw file_error(r, "not found");
    const std::string name = r.filename().string();
    if (!is_plain_file_name(name)) throw file_error(r, "has a name the studio cannot serve (letters, digits, . _ - only)");
    rig::read_rig(r);  // refuse a broken rig now, not in the browser
    fs::copy_file(r, st.root / "rigs" / name, fs::copy_options::overwrite_existing);
  }
  if (!a.average.empty()) {
    if (!fs::is_regular_file(a.average)) throw file_error(a.average, "not found");
    fs::copy_file(a.average, st.root / "average.glb", fs::copy_options::overwrite_existing);
  }
  if (fs::exists(st.root / "average.glb")) st.average = read_average(st.root / "average.glb");

  httplib::Server svr;
  // SO_REUSEADDR only (a restart may rebind at once), not cpp-httplib's SO_REUSEPORT: with it a
  // second studio on the same port started silently and the two split the requests.
  socket_t listening = INVALID_SOCKET;
  svr.set_socket_options([&listening](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    listening = sock;
  });
  svr.set_payload_max_length(a.max_upload_mb * 1024 * 1024);
  svr.set_file_extension_and_mimetype_mapping("glb", "model/gltf-binary");
  // JavaScript as application/x-javascript (a JavaScript type browsers run as modules) because
  // cpp-httplib compresses text/* and application/javascript with brotli at its slowest
  // quality: three.core.js took 2.0 s to send that way, 10 ms plain (the page was ready in 5.5 s, now 1.6-1.8 s).
  svr.set_file_extension_and_mimetype_mapping("mjs", "application/x-javascript");
  svr.set_file_extension_and_mimetype_mapping("js", "application/x-javascript");
  svr.set_file_extension_and_mimetype_mapping("wav", "audio/wav");
  svr.set_mount_point("/three", three.string());
  svr.set_mount_point("/", web.string());
  svr.set_error_handler([&](const httplib::Request& q, httplib::Response& r) {
    if (!r.body.empty()) return;
    std::string msg = r.status == 413   ? "the file is larger than this studio's limit of " + std::to_string(st.max_upload_mb) + " MB"
                      : r.status == 404 ? "not found: " + q.path
                                        : "request refused (HTTP " + std::to_string(r.status) + ")";
    r.set_content(json{{"error", msg}}.dump(), "application/json");
  });
  svr.set_exception_handler([&](const httplib::Request&, httplib::Response& r, std::exception_ptr ep) {
    std::string what = "unknown";
    try {
      std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    send_json(r, {{"error", "the studio failed: " + plain_words(what, st.root)}}, 500);
  });

  svr.Get("/api/rigs", guarded(st, [&](const httplib::Request&, httplib::Response& r) {
    json list = json::array();
    for (const char* area : {"rigs", "out"}) {
      for (const auto& n : st.glb_names(area))
        list.push_back({{"ref", std::string(area) + "/" + n}, {"name", n}, {"url", Studio::url(area, n)}, {"made_here", std::string(area) == "out"}});
    }
    send_json(r, {{"rigs", list}, {"average", st.average.has_value()}, {"languages", {"en-us", "pt-br"}},
                  {"max_upload_mb", st.max_upload_mb}});
  }));

  // The scans uploaded so far, and whether each has landmarks (uploaded with it or placed here).
  svr.Get("/api/scans", guarded(st, [&](const httplib::Request&, httplib::Response& r) {
    json list = json::array();
    for (const auto& n : st.glb_names("uploads")) {
      const std::string lm = st.landmarks_of(fs::path(n).stem().string());
      list.push_back({{"ref", "uploads/" + n}, {"name", n}, {"url", Studio::url("uploads", n)}, {"landmarks", lm.empty() ? json(nullptr) : json(lm)}});
    }
    send_json(r, {{"scans", list}});
  }));

  svr.Get("/api/template", guarded(st, [&](const httplib::Request&, httplib::Response& r) {
    json names = json::array();
    for (const auto& n : landmarks::names()) names.push_back(std::string(n));
    send_json(r, {{"convention", "facerig-48"}, {"names", names}, {"note", "vertex i of every facerig rig is landmark i"}});
  }));

  svr.Get("/api/progress", guarded(st, [&](const httplib::Request&, httplib::Response& r) {
    std::lock_guard g(st.job_mutex);
    const double s = st.job.empty() ? 0.0 : std::chrono::duration<double>(Clock::now() - st.job_started).count();
    send_json(r, {{"job", st.job}, {"seconds", s}});
  }));

  svr.Get(R"(/api/files/([^/]+)/(.+))", guarded(st, [&](const httplib::Request& q, httplib::Response& r) {
    const fs::path p = st.resolve(q.matches[1].str() + "/" + q.matches[2].str());
    const std::string ext = extension_of(p);
    const std::string type = ext == ".glb"    ? "model/gltf-binary"
                             : ext == ".json" ? "application/json"
                             : ext == ".wav"  ? "audio/wav"
                             : ext == ".png"  ? "image/png"
                             : ext == ".jpg"  ? "image/jpeg"
                             : ext == ".mp4"  ? "video/mp4"
                                              : "application/octet-stream";
    r.set_content(read_file(p), type);
    if (q.has_param("download")) r.set_header("Content-Disposition", "attachment; filename=\"" + p.filename().string() + "\"");
  }));

  // The caricature's direction for a face (caricature::caricature_direction), in metres as the
  // page's GLB holds it: the page then caricatures at any factor by itself, P' = P + (F - 1) E,
  // with no request per change.
  svr.Get("/api/caricature-direction", guarded(st, [&](const httplib::Request& q, httplib::Response& r) {
    if (!st.average) throw HttpError{409, "this studio has no average face, so there is no caricature (start it with --average AVG.glb)"};
    if (!q.has_param("rig")) throw HttpError{400, "give the face: /api/caricature-direction?rig=AREA/NAME"};
    const rig::Rig face = read_face(st.resolve(q.get_param_value("rig")));
    caricature::CaricatureOptions o;
    o.with_scale = caricature_with_scale(*st.average, "");
    const Eigen::MatrixXd E = caricature::caricature_direction(face.neutral, st.average->mesh, o);
    const double to_m = metres_per_unit(face.neutral.units);
    // #V * 3 little-endian float32, x y z per vertex: 116 KB for the template, where JSON
    // (compressed by cpp-httplib with brotli) took a second.
    std::string bytes(std::size_t(E.size()) * sizeof(float), '\0');
    auto* out = reinterpret_cast<float*>(bytes.data());
    for (Eigen::Index i = 0; i < E.rows(); ++i)
      for (int c = 0; c < 3; ++c) *out++ = float(E(i, c) * to_m);
    r.set_content(std::move(bytes), "application/octet-stream");
  }));

  // The mouth interior of a face (rig/mouth_interior.h), for the page to draw behind the lips:
  // little-endian int32 L, C, T; int32 loop[L]; float32 B[C*L] (row-major); float32 D[C*3]
  // (metres, as the page's GLB); int32 F[T*3]; float32 colour[3] (linear RGB).
  svr.Get("/api/mouth", guarded(st, [&](const httplib::Request& q, httplib::Response& r) {
    if (!q.has_param("rig")) throw HttpError{400, "give the face: /api/mouth?rig=AREA/NAME"};
    const rig::Rig face = read_face(st.resolve(q.get_param_value("rig")));
    const rig::MouthInterior m = rig::mouth_interior(face.neutral);
    const double to_m = metres_per_unit(face.neutral.units);
    std::string bytes;
    const auto put = [&bytes](auto v) { bytes.append(reinterpret_cast<const char*>(&v), sizeof v); };
    put(std::int32_t(m.loop.size()));
    put(std::int32_t(m.B.rows()));
    put(std::int32_t(m.F.rows()));
    for (int v : m.loop) put(std::int32_t(v));
    for (Eigen::Index i = 0; i < m.B.rows(); ++i)
      for (Eigen::Index j = 0; j < m.B.cols(); ++j) put(float(m.B(i, j)));
    for (Eigen::Index i = 0; i < m.D.rows(); ++i)
      for (int c = 0; c < 3; ++c) put(float(m.D(i, c) * to_m));
    for (Eigen::Index i = 0; i < m.F.rows(); ++i)
      for (int c = 0; c < 3; ++c) put(std::int32_t(m.F(i, c)));
    for (int c = 0; c < 3; ++c) put(float(m.colour(c)));
    r.set_content(std::move(bytes), "application/octet-stream");
  }));

  svr.Post("/api/speak", guarded(st, [&](const httplib::Request& q, httplib::Response& r) {
    const json j = body_json(q);
    const fs::path rig = st.resolve(field(j, "rig"));
    const std::string text = field(j, "text");
    if (text.empty() || text.size() > 2000) throw HttpError{400, "the text must have 1 to 2000 characters"};
    SpeakArgs s;
    s.rig = rig;
    s.text = text;
    s.lang = j.value("lang", "en-us");
    if (s.lang != "en-us" && s.lang != "pt-br") throw HttpError{400, "the language must be en-us or pt-br, not '" + s.lang + "'"};
    s.expression = j.value("expression", "");
    s.quiet = true;
    if (j.contains("audio")) {  // a recorded voice (uploaded) and its transcript
      s.audio = st.resolve(field(j, "audio"));
      if (!one_of(extension_of(s.audio), kSoundTypes)) throw HttpError{400, "the recording must be a .wav, .flac or .ogg upload"};
    }
    Job job(st, s.audio.empty() ? "speaking" : "timing the visemes to the recording");
    const std::string name = plain_stem(stem_of(rig), 32) + "-says-" + std::to_string(++st.counter);
    s.out = st.root / "speech" / name;
    const Spoken spoken = speak_to_files(s);
    prune_speech(st.root / "speech", kSpeechKept);
    send_json(r, {{"audio", Studio::url("speech", name + ".wav")},
                  {"track", Studio::url("speech", name + ".visemes.json")},
                  {"rig", Studio::url("speech", name + ".glb")},
                  {"ref", "speech/" + name + ".glb"},
                  {"duration", spoken.duration}});
  }));

  // A caricature saved as a rig of its own (the page shows any factor without this).
  svr.Post("/api/caricature", guarded(st, [&](const httplib::Request& q, httplib::Response& r) {
    const json j = body_json(q);
    if (!st.average) throw HttpError{409, "this studio has no average face, so there is no caricature (start it with --average AVG.glb)"};
    CaricatureArgs c;
    c.face = st.resolve(field(j, "rig"));
    c.average = st.root / "average.glb";
    if (!j.contains("factor") || !j["factor"].is_number()) throw HttpError{400, "missing number field \"factor\""};
    c.factor = j["factor"].get<double>();
    if (!(c.factor >= 0 && c.factor <= 4)) throw HttpError{400, "the caricature factor must be from 0 to 4"};
    c.quiet = true;
    char f[16];
    std::snprintf(f, sizeof f, "%.2f", c.factor);
    const std::string name = plain_stem(stem_of(c.face), 40) + "-caricature-" + f + ".glb";
    Job job(st, "caricature");
    c.out = st.root / "out" / name;
    run_caricature(c);
    send_json(r, {{"rig", Studio::url("out", name)}, {"ref", "out/" + name}});
  }));

  svr.Post("/api/upload", guarded(st, [&](const httplib::Request& q, httplib::Response& r) { send_json(r, upload(st, q)); }));

  svr.Post("/api/transfer", guarded(st, [&](const httplib::Request& q, httplib::Response& r) {
    const json j = body_json(q);
    TransferArgs t;
    t.base = st.resolve(field(j, "rig"));
    t.to = st.resolve(field(j, "scan"));
    if (j.contains("landmarks")) {
      t.landmarks = st.resolve(field(j, "landmarks"));
    } else if (const std::string own = st.landmarks_of(stem_of(t.to)); !own.empty()) {
      t.landmarks = st.root / own;  // the scan's own: placed with the landmark tool, or uploaded with it
    }
    t.method = j.value("method", "deformation");
    t.quiet = true;
    Job job(st, "transferring onto " + t.to.filename().string());
    if (t.landmarks.empty() && io::read_mesh(t.to, {.load_texture = false}).V.rows() != rig::read_rig(t.base).neutral.V.rows())
      throw HttpError{422, t.to.filename().string() + " has no landmarks yet: upload its landmark file together with the scan, "
                                                      "or place the 48 points on it with the Landmarks tool"};
    const std::string name = unused_stem(st.root / "out", plain_stem(stem_of(t.base), 32) + "-on-" + plain_stem(stem_of(t.to), 32), {".glb"}) + ".glb";
    t.out = st.root / "out" / name;
    run_transfer(t);
    send_json(r, {{"rig", Studio::url("out", name)}, {"ref", "out/" + name}});
  }));

  svr.Post("/api/landmarks", guarded(st, [&](const httplib::Request& q, httplib::Response& r) {
    const json j = body_json(q);
    const fs::path scan = st.resolve(field(j, "scan"));
    if (!j.contains("points") || !j["points"].is_object()) throw HttpError{400, "missing object field \"points\" (name -> [x, y, z])"};
    const json file = {{"convention", "facerig-48"}, {"landmarks", j["points"]}};
    const landmarks::Landmarks lm = landmarks::parse_landmarks(file.dump(), "the placed points");
    Job job(st, "checking the landmarks");
    const Mesh mesh = io::read_mesh(scan, {.load_texture = false});
    landmarks::check_on_surface(lm, geometry::MeshQuery(mesh.V, mesh.F), scan.filename().string());
    const std::string name = stem_of(scan) + ".landmarks.json";
    landmarks::write_landmarks(st.root / "landmarks" / name, lm, {{"placed_with", "facerig studio"}, {"mesh", scan.filename().string()}});
    send_json(r, {{"ref", "landmarks/" + name}, {"url", Studio::url("landmarks", name)},
                  {"download", Studio::url("landmarks", name) + "?download=1"}});
  }));

  svr.Post("/api/shutdown", guarded(st, [&](const httplib::Request& q, httplib::Response& r) {
    if (q.remote_addr != "127.0.0.1" && q.remote_addr != "::1") throw HttpError{403, "only from this machine"};
    send_json(r, {{"stopping", true}});
    std::thread([&svr] {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      svr.stop();
    }).detach();
  }));

  int port = a.port;
  if (port == 0) {
    port = svr.bind_to_any_port(a.host);
  } else if (!svr.bind_to_port(a.host, port)) {
    throw Error("studio: port " + std::to_string(port) + " on " + a.host +
                " is taken (another studio, or another program, listens there): stop it, or give another --port (0 picks a free one)");
  }
  if (port <= 0) throw Error("studio: cannot listen on " + a.host);
  // cpp-httplib 0.11 listens with a backlog of 5: 40 clients connecting at once had some
  // connections reset (1 to 7 of 200 requests in the load test). Linux takes a second
  // listen() on the socket as a new backlog.
  if (listening != INVALID_SOCKET) ::listen(listening, 128);
  std::printf("facerig studio: http://%s:%d/  (workspace %s)\n", a.host.c_str(), port, st.root.string().c_str());
  std::fflush(stdout);
  svr.listen_after_bind();
  return 0;
}

}  // namespace facerig::app
