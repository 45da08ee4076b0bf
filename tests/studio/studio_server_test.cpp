// The studio's server as a process: bad requests get 4xx answers with a message, and it
// stays up for the next one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <regex>
#include <atomic>
#include <thread>
#include <vector>

#include "core/files.h"
#include "landmarks/facerig48.h"
#include "rig/rig.h"
#include "speech/audio.h"
#include "speech/tts.h"
#include "test_support.h"

// Last: it pulls in system headers whose macros clash with Eigen's templates.
#include <httplib.h>

namespace fs = std::filesystem;
using namespace facerig;

namespace {

// `facerig studio` on a free port, stopped through its API at the end.
struct Server {
  FILE* pipe = nullptr;
  int port = 0;
  explicit Server(const fs::path& workspace, const std::string& extra) {
    std::string cmd = std::string(FACERIG_CLI);
    cmd.append(" studio --port 0 --workspace '").append(workspace.string()).append("' ").append(extra).append(" 2>&1");
    pipe = popen(cmd.c_str(), "r");
    char line[512];
    if (pipe && std::fgets(line, sizeof line, pipe)) {
      std::smatch m;
      const std::string s(line);
      if (std::regex_search(s, m, std::regex(R"(http://127\.0\.0\.1:(\d+)/)"))) port = std::stoi(m[1]);
      else ADD_FAILURE() << "studio said: " << s;
    }
  }
  ~Server() {
    if (port) httplib::Client("127.0.0.1", port).Post("/api/shutdown");
    if (pipe) pclose(pipe);
  }
};

// A tetrahedron in millimetres (ASCII PLY), as a scan to upload.
const std::string kTetrahedronPly =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n50 0 0\n0 50 0\n0 0 50\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

// The answer's HTTP status, -1 when there was none (the server did not answer).
int status_of(const httplib::Result& r) { return r ? r->status : -1; }

std::string error_of(const httplib::Result& r) {
  if (!r) return "no answer";
  const auto j = nlohmann::json::parse(r->body, nullptr, false);
  return j.is_object() && j.contains("error") ? j["error"].get<std::string>() : "no JSON error in: " + r->body;
}

}  // namespace

TEST(Studio, SafeNamesKeepEveryPathInsideTheWorkspace) {
  EXPECT_TRUE(is_plain_file_name("face.glb"));
  EXPECT_TRUE(is_plain_file_name("speak-3.visemes.json"));
  for (const char* bad : {"", "..", "../x.glb", "a/b.glb", ".hidden", "x..glb", "a\\b", "/etc/passwd", "face.glb\n"})
    EXPECT_FALSE(is_plain_file_name(bad)) << bad;
}

TEST(Studio, WorkspaceNamesSortAsPeopleCountAndNeverOverwrite) {
  EXPECT_TRUE(natural_less("caricature-7", "caricature-10"));
  EXPECT_FALSE(natural_less("caricature-10", "caricature-7"));
  EXPECT_TRUE(natural_less("face-2.glb", "face-10.glb"));
  EXPECT_TRUE(natural_less("a-007", "a-8"));
  EXPECT_TRUE(natural_less("abc", "abd"));
  EXPECT_TRUE(natural_less("ab", "abc"));
  EXPECT_FALSE(natural_less("abc", "abc"));
  std::vector<std::string> names = {"x-10", "x-9", "x-1", "w"};
  std::sort(names.begin(), names.end(), [](const auto& a, const auto& b) { return natural_less(a, b); });
  EXPECT_EQ(names, (std::vector<std::string>{"w", "x-1", "x-9", "x-10"}));

  EXPECT_EQ(plain_stem("Lee Perry-Smith's scan"), "Lee-Perry-Smith-s-scan");
  EXPECT_EQ(plain_stem("../../etc/passwd"), "etc-passwd");
  EXPECT_EQ(plain_stem("..."), "file");
  EXPECT_EQ(plain_stem("Olá, mundo!"), "Ol-mundo");
  EXPECT_EQ(plain_stem(std::string(100, 'a')).size(), 48u);
  for (const char* t : {"a b", "..x..", "-x-", "é"}) EXPECT_TRUE(is_plain_file_name(plain_stem(t) + ".glb")) << t;

  const fs::path dir = test::scratch("studio-names");
  EXPECT_EQ(unused_stem(dir, "neutral", {".glb", ".landmarks.json"}), "neutral");
  write_file_atomically(dir / "neutral.glb", "x");
  EXPECT_EQ(unused_stem(dir, "neutral", {".glb", ".landmarks.json"}), "neutral-2");
  write_file_atomically(dir / "neutral-2.landmarks.json", "x");
  EXPECT_EQ(unused_stem(dir, "neutral", {".glb", ".landmarks.json"}), "neutral-3");
}

TEST(Studio, BadRequestsGetClearErrorsAndTheServerStaysUp) {
  const fs::path ws = test::scratch("studio-server");
  const fs::path rig = ws.parent_path() / "studio-server-rig.glb";
  rig::write_rig(rig, test::sample_rig(1));
  Server s(ws / "workspace", std::string("'").append(rig.string()).append("' --max-upload-mb 1"));
  ASSERT_GT(s.port, 0);
  httplib::Client c("127.0.0.1", s.port);

  auto rigs = c.Get("/api/rigs");
  ASSERT_EQ(status_of(rigs), 200);
  EXPECT_NE(rigs->body.find("rigs/studio-server-rig.glb"), std::string::npos);
  auto glb = c.Get("/api/files/rigs/studio-server-rig.glb");
  ASSERT_EQ(status_of(glb), 200);
  EXPECT_EQ(glb->body.substr(0, 4), "glTF");

  // Path traversal, in every spelling, never leaves the workspace.
  for (const char* p : {"/api/files/rigs/..%2F..%2Fetc%2Fpasswd", "/api/files/../../etc/passwd", "/api/files/rigs/%2e%2e%2fsecret",
                        "/api/files/etc/passwd", "/../../etc/passwd", "/three/../../../etc/passwd"}) {
    auto r = c.Get(p);
    ASSERT_TRUE(r) << p;
    EXPECT_GE(r->status, 400) << p;
    EXPECT_LT(r->status, 500) << p;
    EXPECT_EQ(r->body.find("root:"), std::string::npos) << p;
  }
  auto trav = c.Post("/api/speak", R"({"rig": "rigs/../../x.glb", "text": "hi"})", "application/json");
  EXPECT_EQ(status_of(trav), 400);
  EXPECT_NE(error_of(trav).find("not an allowed file name"), std::string::npos) << error_of(trav);

  // Malformed JSON, a missing field, an unknown rig.
  auto bad = c.Post("/api/speak", "{not json", "application/json");
  EXPECT_EQ(status_of(bad), 400);
  EXPECT_NE(error_of(bad).find("malformed JSON"), std::string::npos);
  auto missing = c.Post("/api/speak", R"({"rig": "rigs/studio-server-rig.glb"})", "application/json");
  EXPECT_EQ(status_of(missing), 400);
  EXPECT_NE(error_of(missing).find("\"text\""), std::string::npos);
  auto unknown = c.Post("/api/speak", R"({"rig": "rigs/nobody.glb", "text": "hi"})", "application/json");
  EXPECT_EQ(status_of(unknown), 404);
  EXPECT_NE(error_of(unknown).find("nobody.glb"), std::string::npos);
  auto lang = c.Post("/api/speak", R"({"rig": "rigs/studio-server-rig.glb", "text": "hi", "lang": "xx-nope"})", "application/json");
  EXPECT_GE(status_of(lang), 400);
  EXPECT_LT(status_of(lang), 500);

  // Uploads: too large, the wrong type, a bad name.
  httplib::MultipartFormDataItems big = {{"file", std::string(2 * 1024 * 1024, 'x'), "big.ply", "application/octet-stream"}};
  auto over = c.Post("/api/upload", big);
  ASSERT_EQ(status_of(over), 413);
  EXPECT_NE(error_of(over).find("larger than this studio's limit of 1 MB"), std::string::npos) << error_of(over);
  httplib::MultipartFormDataItems exe = {{"file", "MZ...", "tool.exe", "application/octet-stream"}};
  auto type = c.Post("/api/upload", exe);
  EXPECT_EQ(status_of(type), 415);
  httplib::MultipartFormDataItems sneaky = {{"file", "ply", "..hidden.ply", "application/octet-stream"}};
  auto name = c.Post("/api/upload", sneaky);
  EXPECT_EQ(status_of(name), 400);
  // Landmarks that are not 48 named points, and a caricature without an average.
  // A scan that is not one is refused when it arrives, naming it, with no server path.
  httplib::MultipartFormDataItems empty = {{"file", "ply\nformat ascii 1.0\nend_header\n", "empty.ply", "application/octet-stream"}};
  auto nothing = c.Post("/api/upload", empty);
  EXPECT_EQ(status_of(nothing), 422);
  EXPECT_NE(error_of(nothing).find("empty.ply"), std::string::npos) << error_of(nothing);
  EXPECT_EQ(error_of(nothing).find(ws.string()), std::string::npos) << error_of(nothing);
  EXPECT_EQ(error_of(nothing).find(".incoming"), std::string::npos) << error_of(nothing);
  httplib::MultipartFormDataItems ok = {{"file", kTetrahedronPly, "tiny.ply", "application/octet-stream"}};
  auto up = c.Post("/api/upload", ok);
  ASSERT_EQ(status_of(up), 200) << error_of(up);
  EXPECT_NE(up->body.find("uploads/tiny.glb"), std::string::npos) << up->body;
  auto again_up = c.Post("/api/upload", ok);  // the same name again: kept apart, not overwritten
  EXPECT_NE(again_up->body.find("uploads/tiny-2.glb"), std::string::npos) << again_up->body;
  auto few = c.Post("/api/landmarks", R"({"scan": "uploads/tiny.glb", "points": {"chin": [0, 0, 0]}})", "application/json");
  EXPECT_GE(status_of(few), 400);
  EXPECT_LT(status_of(few), 500);
  auto car = c.Post("/api/caricature", R"({"rig": "rigs/studio-server-rig.glb", "factor": 1.5})", "application/json");
  EXPECT_EQ(status_of(car), 409);

  // Still up, still right.
  auto again = c.Get("/api/rigs");
  ASSERT_EQ(status_of(again), 200);
  auto page = c.Get("/");
  ASSERT_EQ(status_of(page), 200);
  EXPECT_NE(page->body.find("facerig studio"), std::string::npos);
  auto three = c.Get("/three/build/three.module.js");
  ASSERT_EQ(status_of(three), 200);
}

TEST(Studio, TheLandmarkGuideExplainsEachOfThe48PointsInOrder) {
  const auto guide = nlohmann::ordered_json::parse(read_file(fs::path(FACERIG_SOURCE_DIR) / "web/studio/landmark-guide.json"));
  std::vector<std::string> keys;
  for (const auto& [name, text] : guide["points"].items()) {
    keys.push_back(name);
    EXPECT_GT(text.get<std::string>().size(), 20u) << name;
  }
  std::vector<std::string> names;
  for (const auto& n : landmarks::names()) names.emplace_back(n);
  EXPECT_EQ(keys, names);
}

TEST(Studio, APortIsHeldByOneStudioAndANumberOutOfRangeIsRefused) {
  const fs::path ws = test::scratch("studio-port");
  Server first(ws / "a", "");
  ASSERT_GT(first.port, 0);
  // A second studio on the same port exits with an error naming the port (it used to start
  // and share the port: cpp-httplib sets SO_REUSEPORT).
  const auto second = test::run_cli_command("timeout 20 '" + std::string(FACERIG_CLI) + "' studio --port " + std::to_string(first.port) +
                                            " --workspace '" + (ws / "b").string() + "'");
  EXPECT_NE(second.exit_code, 0) << second.output;
  EXPECT_NE(second.output.find("port " + std::to_string(first.port)), std::string::npos) << second.output;
  EXPECT_NE(second.output.find("taken"), std::string::npos) << second.output;
  // The first one still answers.
  EXPECT_EQ(status_of(httplib::Client("127.0.0.1", first.port).Get("/api/rigs")), 200);
  for (const char* bad : {"99999", "-1", "65536"}) {
    const auto r = test::run_cli_command("timeout 20 '" + std::string(FACERIG_CLI) + "' studio --port " + bad + " --workspace '" + (ws / "c").string() + "'");
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_NE(r.output.find("not a TCP port"), std::string::npos) << bad << ": " << r.output;
  }
}

TEST(Studio, TwoHundredConcurrentRequestsLeaveItUpAndLeakNoFile) {
  const fs::path ws = test::scratch("studio-load");
  const fs::path rig = ws.parent_path() / "studio-load-rig.glb";
  rig::write_rig(rig, test::sample_rig(1));
  Server s(ws / "workspace", std::string("'").append(rig.string()).append("'"));
  ASSERT_GT(s.port, 0);
  constexpr int kThreads = 40, kEach = 5;
  std::atomic<int> uploads{0}, speeches{0}, unanswered{0}, wrong{0}, retried{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      httplib::Client c("127.0.0.1", s.port);
      c.set_read_timeout(120, 0);
      for (int k = 0; k < kEach; ++k) {
        const int kind = (t * kEach + k) % 10;
        const int want = kind < 7 ? 200 : kind == 7 ? 400 : 422;
        const auto send = [&]() -> httplib::Result {
          if (kind < 4) return c.Post("/api/upload", httplib::MultipartFormDataItems{{"file", kTetrahedronPly, "scan.ply", "application/octet-stream"}});
          if (kind == 4) return c.Post("/api/speak", R"({"rig": "rigs/studio-load-rig.glb", "text": "hi there"})", "application/json");
          if (kind == 5) return c.Get("/api/rigs");
          if (kind == 6) return c.Get("/api/files/rigs/studio-load-rig.glb");
          if (kind == 7) return c.Post("/api/speak", "{broken", "application/json");
          return c.Post("/api/upload", httplib::MultipartFormDataItems{{"file", "ply\nnonsense", "bad.ply", "text/plain"}});
        };
        httplib::Result r = send();
        // A connection reset is tried again once, as a browser would (and counted: with
        // cpp-httplib's backlog of 5, 1 to 7 of the 200 were; the studio now listens with 128).
        if (!r) {
          ++retried;
          c.stop();
          r = send();
        }
        if (status_of(r) == 200 && kind < 4) ++uploads;
        if (status_of(r) == 200 && kind == 4) ++speeches;
        if (!r && ++unanswered == 1) ADD_FAILURE() << "kind " << kind << " unanswered: " << httplib::to_string(r.error());
        else if (r) if (r->status != want && ++wrong == 1) ADD_FAILURE() << "kind " << kind << ": " << r->status << " " << r->body;
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(unanswered.load(), 0);
  std::printf("200 requests from 40 threads: %d tried again after a connection error\n", retried.load());
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_EQ(uploads.load(), 80);
  EXPECT_EQ(speeches.load(), 20);
  // Still up; every upload its own file; no incoming leftovers; speech kept to its last 24.
  EXPECT_EQ(status_of(httplib::Client("127.0.0.1", s.port).Get("/api/rigs")), 200);
  int glbs = 0, speech_files = 0, incoming = 0;
  for (const auto& e : fs::directory_iterator(ws / "workspace/uploads")) glbs += e.path().extension() == ".glb";
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(ws / "workspace/speech")) ++speech_files;
  if (fs::exists(ws / "workspace/.incoming"))
    for ([[maybe_unused]] const auto& e : fs::recursive_directory_iterator(ws / "workspace/.incoming")) ++incoming;
  EXPECT_GE(glbs, 80);
  EXPECT_LE(glbs, 80 + retried.load());  // a retried upload may have arrived the first time too
  EXPECT_EQ(retried.load(), 0);
  EXPECT_LE(speech_files, 3 * 24);
  EXPECT_GE(speech_files, 3 * 20);
  EXPECT_EQ(incoming, 0);
  for (const auto& e : fs::recursive_directory_iterator(ws / "workspace"))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(StudioBrowser, FeaturesCombineAndTheLandmarkToolWorksAtTwoWindowSizesInChromium) {
  for (const fs::path& need : {fs::path("/usr/bin/chromium"), fs::path(FACERIG_SOURCE_DIR) / "tools/js/node_modules/playwright-core",
                              fs::path(FACERIG_SOURCE_DIR) / "tools/js/node_modules/three"})
    if (!fs::exists(need)) GTEST_SKIP() << "skipped: " << need << " not found (tools/setup.sh installs it)";
  const fs::path in = test::scratch("studio-browser");
  for (unsigned seed : {1u, 2u, 3u}) rig::write_rig(in / std::string("r").append(std::to_string(seed)).append(".glb"), test::sample_rig(seed));
  auto avg = test::run_cli("average '" + (in / "r1.glb").string() + "' '" + (in / "r2.glb").string() + "' '" + (in / "r3.glb").string() +
                           "' -o '" + (in / "avg.glb").string() + "' --texture-size 256 --quiet");
  ASSERT_EQ(avg.exit_code, 0) << avg.output;
  const fs::path subject = test::sample_subject(1);
  fs::create_directories(in / "subject");
  for (const char* f : {"neutral.ply", "neutral.png", "neutral.landmarks.json"}) fs::copy_file(subject / f, in / "subject" / f);
  auto glb = test::run_cli("convert '" + (subject / "neutral.ply").string() + "' -o '" + (in / "neutral.glb").string() + "' --quiet");
  ASSERT_EQ(glb.exit_code, 0) << glb.output;
  write_file_atomically(in / "broken.ply", read_file(subject / "neutral.ply").substr(0, 3000));  // a truncated binary PLY
  speech::SynthesisOptions other;  // a recorded voice: another voice than the studio's, slower
  other.variant = "m3";
  other.rate = 150;
  const speech::Speech said = speech::synthesise("Hello world, this is a talking face.", "en-us", other);
  speech::write_audio(in / "voice.wav", speech::from_pcm16(said.samples, said.sample_rate));
  const fs::path shots = fs::path(FACERIG_BINARY_DIR) / "studio-screenshots";
  // (Built with append: GCC 12 warns falsely on "'" + std::string.)
  std::string cmd = "node ";
  for (const std::string& arg : {std::string(FACERIG_SOURCE_DIR) + "/tests/studio/studio_e2e.mjs", std::string(FACERIG_CLI), in.string(), shots.string()})
    cmd.append("'").append(arg).append("' ");
  const auto r = test::run_cli_command(cmd);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("all passed"), std::string::npos) << r.output;
  for (const char* s : {"loaded", "caricature", "speaking", "landmarks-1280", "transfer", "narrow", "landmarks-800"})
    EXPECT_GT(fs::file_size(shots / (std::string("studio-") + s + ".png")), 10000u) << s;
}
