#include "app/studio.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <mutex>
#include <thread>
#include <algorithm>

#include "app/output.h"
#include "app/verbs.h"
#include "core/error.h"
#include "core/files.h"
#include "geometry/mesh_query.h"
#include "io/mesh_io.h"
#include "landmarks/facerig48.h"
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

const std::vector<std::string> kAreas = {"rigs", "out", "uploads", "landmarks"};
const std::vector<std::string> kUploadTypes = {".ply", ".obj", ".glb", ".json", ".png", ".jpg", ".jpeg"};

struct Studio {
  fs::path root;
  std::mutex work;  // one job at a time: espeak-ng and the renderer keep global state
  std::atomic<int> counter{0};
  bool has_average = false;

  // "area/name" (from the page) -> a path inside the workspace, or an HTTP error.
  fs::path resolve(const std::string& ref, bool must_exist = true) const {
    const auto slash = ref.find('/');
    if (slash == std::string::npos) throw HttpError{400, "'" + ref + "': give AREA/NAME, e.g. rigs/face.glb"};
    const std::string area = ref.substr(0, slash), name = ref.substr(slash + 1);
    if (std::find(kAreas.begin(), kAreas.end(), area) == kAreas.end())
      throw HttpError{400, "'" + area + "' is not a workspace area (rigs, out, uploads, landmarks)"};
    if (!is_plain_file_name(name)) throw HttpError{400, "'" + name + "' is not an allowed file name (letters, digits, . _ -; no folders)"};
    const fs::path p = root / area / name;
    if (must_exist && !fs::is_regular_file(p)) throw HttpError{404, "no " + area + "/" + name + " in the workspace"};
    return p;
  }
  std::string fresh(const std::string& stem) { return stem + "-" + std::to_string(++counter); }
  static std::string url(const std::string& area, const std::string& name) { return "/api/files/" + area + "/" + name; }
};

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

// A job that writes a new rig, out/<stem>-N.glb (one job at a time), answered with its URL
// and workspace reference.
void make_rig(Studio& st, httplib::Response& r, const std::string& stem, const std::function<void(const fs::path&)>& job) {
  std::lock_guard lock(st.work);
  const std::string name = st.fresh(stem) + ".glb";
  job(st.root / "out" / name);
  send_json(r, {{"rig", Studio::url("out", name)}, {"ref", "out/" + name}});
}

// Every handler: HTTP errors and facerig errors become JSON messages; nothing escapes.
httplib::Server::Handler guarded(std::function<void(const httplib::Request&, httplib::Response&)> f) {
  return [f = std::move(f)](const httplib::Request& q, httplib::Response& r) {
    try {
      f(q, r);
    } catch (const HttpError& e) {
      send_json(r, {{"error", e.message}}, e.status);
    } catch (const Error& e) {
      send_json(r, {{"error", e.what()}}, 422);
    } catch (const std::exception& e) {
      send_json(r, {{"error", std::string("internal error: ") + e.what()}}, 500);
    }
  };
}

fs::path default_under_source(const char* sub) { return fs::path(FACERIG_SOURCE_DIR) / sub; }

}  // namespace

int run_studio(const StudioArgs& a) {
  Studio st;
  st.root = fs::absolute(a.workspace);
  for (const auto& area : kAreas) fs::create_directories(st.root / area);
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
  st.has_average = fs::exists(st.root / "average.glb");

  httplib::Server svr;
  svr.set_payload_max_length(a.max_upload_mb * 1024 * 1024);
  svr.set_file_extension_and_mimetype_mapping("glb", "model/gltf-binary");
  svr.set_file_extension_and_mimetype_mapping("mjs", "text/javascript");
  svr.set_file_extension_and_mimetype_mapping("js", "text/javascript");
  svr.set_file_extension_and_mimetype_mapping("wav", "audio/wav");
  svr.set_mount_point("/three", three.string());
  svr.set_mount_point("/", web.string());
  svr.set_error_handler([](const httplib::Request& q, httplib::Response& r) {
    if (!r.body.empty()) return;
    std::string msg = r.status == 413   ? "the upload is larger than the studio accepts"
                      : r.status == 404 ? "not found: " + q.path
                                        : "request refused (HTTP " + std::to_string(r.status) + ")";
    r.set_content(json{{"error", msg}}.dump(), "application/json");
  });
  svr.set_exception_handler([](const httplib::Request&, httplib::Response& r, std::exception_ptr ep) {
    std::string what = "unknown";
    try {
      std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    send_json(r, {{"error", "internal error: " + what}}, 500);
  });

  svr.Get("/api/rigs", guarded([&](const httplib::Request&, httplib::Response& r) {
    json list = json::array();
    for (const char* area : {"rigs", "out"}) {
      std::vector<std::string> names;
      for (const auto& e : fs::directory_iterator(st.root / area))
        if (e.path().extension() == ".glb" && is_plain_file_name(e.path().filename().string())) names.push_back(e.path().filename().string());
      std::sort(names.begin(), names.end());
      for (const auto& n : names) list.push_back({{"ref", std::string(area) + "/" + n}, {"name", n}, {"url", Studio::url(area, n)}});
    }
    send_json(r, {{"rigs", list}, {"average", st.has_average}, {"languages", {"en-us", "pt-br"}}});
  }));

  svr.Get("/api/template", guarded([&](const httplib::Request&, httplib::Response& r) {
    json names = json::array();
    for (const auto& n : landmarks::names()) names.push_back(std::string(n));
    send_json(r, {{"convention", "facerig-48"}, {"names", names},
                  {"note", "vertex i of every facerig rig is landmark i"}});
  }));

  svr.Get(R"(/api/files/([^/]+)/(.+))", guarded([&](const httplib::Request& q, httplib::Response& r) {
    const fs::path p = st.resolve(q.matches[1].str() + "/" + q.matches[2].str());
    const std::string ext = extension_of(p);
    const std::string type = ext == ".glb"    ? "model/gltf-binary"
                             : ext == ".json" ? "application/json"
                             : ext == ".wav"  ? "audio/wav"
                             : ext == ".png"  ? "image/png"
                             : ext == ".mp4"  ? "video/mp4"
                                              : "application/octet-stream";
    r.set_content(read_file(p), type);
  }));

  svr.Post("/api/speak", guarded([&](const httplib::Request& q, httplib::Response& r) {
    const json j = body_json(q);
    const fs::path rig = st.resolve(field(j, "rig"));
    const std::string text = field(j, "text");
    if (text.empty() || text.size() > 2000) throw HttpError{400, "the text must have 1 to 2000 characters"};
    SpeakArgs s;
    s.rig = rig;
    s.text = text;
    s.lang = j.value("lang", "en-us");
    s.expression = j.value("expression", "");
    s.quiet = true;
    std::lock_guard lock(st.work);
    const std::string name = st.fresh("speak");
    s.out = st.root / "out" / name;
    const Spoken spoken = speak_to_files(s);
    print_written(spoken.written);
    send_json(r, {{"audio", Studio::url("out", name + ".wav")},
                  {"track", Studio::url("out", name + ".visemes.json")},
                  {"rig", Studio::url("out", name + ".glb")},
                  {"ref", "out/" + name + ".glb"},
                  {"duration", spoken.duration}});
  }));

  svr.Post("/api/caricature", guarded([&](const httplib::Request& q, httplib::Response& r) {
    const json j = body_json(q);
    if (!st.has_average) throw HttpError{409, "the studio has no average face: start it with --average AVG.glb"};
    CaricatureArgs c;
    c.face = st.resolve(field(j, "rig"));
    c.average = st.root / "average.glb";
    if (!j.contains("factor") || !j["factor"].is_number()) throw HttpError{400, "missing number field \"factor\""};
    c.factor = j["factor"].get<double>();
    c.quiet = true;
    make_rig(st, r, "caricature", [&](const fs::path& out) {
      c.out = out;
      run_caricature(c);
    });
  }));

  svr.Post("/api/upload", guarded([&](const httplib::Request& q, httplib::Response& r) {
    if (!q.is_multipart_form_data() || !q.has_file("file"))
      throw HttpError{400, "send the file as multipart/form-data in a field named \"file\""};
    const auto f = q.get_file_value("file");
    const std::string name = fs::path(f.filename).filename().string();
    if (!is_plain_file_name(name)) throw HttpError{400, "'" + f.filename + "' is not an allowed file name (letters, digits, . _ -)"};
    const std::string ext = extension_of(name);
    if (std::find(kUploadTypes.begin(), kUploadTypes.end(), ext) == kUploadTypes.end())
      throw HttpError{415, "'" + name + "': the studio takes .ply .obj .glb .json .png .jpg files"};
    if (f.content.empty()) throw HttpError{400, "'" + name + "' is empty"};
    write_file_atomically(st.root / "uploads" / name, f.content);
    send_json(r, {{"ref", "uploads/" + name}, {"url", Studio::url("uploads", name)}, {"bytes", f.content.size()}});
  }));

  svr.Post("/api/transfer", guarded([&](const httplib::Request& q, httplib::Response& r) {
    const json j = body_json(q);
    TransferArgs t;
    t.base = st.resolve(field(j, "rig"));
    t.to = st.resolve(field(j, "scan"));
    if (j.contains("landmarks")) t.landmarks = st.resolve(field(j, "landmarks"));
    t.method = j.value("method", "deformation");
    t.quiet = true;
    make_rig(st, r, "transfer", [&](const fs::path& out) {
      t.out = out;
      run_transfer(t);
    });
  }));

  svr.Post("/api/landmarks", guarded([&](const httplib::Request& q, httplib::Response& r) {
    const json j = body_json(q);
    const fs::path scan = st.resolve(field(j, "scan"));
    if (!j.contains("points") || !j["points"].is_object()) throw HttpError{400, "missing object field \"points\" (name -> [x, y, z])"};
    const json file = {{"convention", "facerig-48"}, {"landmarks", j["points"]}};
    const landmarks::Landmarks lm = landmarks::parse_landmarks(file.dump(), "the placed points");
    std::lock_guard lock(st.work);
    const Mesh mesh = io::read_mesh(scan, {.load_texture = false});
    landmarks::check_on_surface(lm, geometry::MeshQuery(mesh.V, mesh.F), scan.filename().string());
    const std::string name = scan.stem().string() + ".landmarks.json";
    landmarks::write_landmarks(st.root / "landmarks" / name, lm, {{"placed_with", "facerig studio"}, {"mesh", scan.filename().string()}});
    send_json(r, {{"ref", "landmarks/" + name}, {"url", Studio::url("landmarks", name)}});
  }));

  svr.Post("/api/shutdown", guarded([&](const httplib::Request& q, httplib::Response& r) {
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
    throw Error("studio: cannot listen on " + a.host + ":" + std::to_string(port) + " (in use? try --port 0)");
  }
  if (port <= 0) throw Error("studio: cannot listen on " + a.host);
  std::printf("facerig studio: http://%s:%d/  (workspace %s)\n", a.host.c_str(), port, st.root.string().c_str());
  std::fflush(stdout);
  svr.listen_after_bind();
  return 0;
}

}  // namespace facerig::app
