// The studio's server as a process: bad requests get 4xx answers with a message, and it
// stays up for the next one.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <regex>

#include "core/files.h"
#include "rig/rig.h"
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
  EXPECT_NE(error_of(over).find("larger"), std::string::npos) << error_of(over);
  httplib::MultipartFormDataItems exe = {{"file", "MZ...", "tool.exe", "application/octet-stream"}};
  auto type = c.Post("/api/upload", exe);
  EXPECT_EQ(status_of(type), 415);
  httplib::MultipartFormDataItems sneaky = {{"file", "ply", "..hidden.ply", "application/octet-stream"}};
  auto name = c.Post("/api/upload", sneaky);
  EXPECT_EQ(status_of(name), 400);
  // Landmarks that are not 48 named points, and a caricature without an average.
  httplib::MultipartFormDataItems ok = {{"file", "ply\nformat ascii 1.0\nend_header\n", "tiny.ply", "application/octet-stream"}};
  auto up = c.Post("/api/upload", ok);
  ASSERT_EQ(status_of(up), 200) << error_of(up);
  auto few = c.Post("/api/landmarks", R"({"scan": "uploads/tiny.ply", "points": {"chin": [0, 0, 0]}})", "application/json");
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

TEST(StudioBrowser, PageLoadsMixesSpeaksAndPlacesLandmarksInChromium) {
  for (const fs::path& need : {fs::path("/usr/bin/chromium"), fs::path(FACERIG_SOURCE_DIR) / "tools/js/node_modules/playwright-core",
                              fs::path(FACERIG_SOURCE_DIR) / "tools/js/node_modules/three"})
    if (!fs::exists(need)) GTEST_SKIP() << "skipped: " << need << " not found (tools/setup.sh installs it)";
  const fs::path dir = test::scratch("studio-browser");
  rig::write_rig(dir / "sample.glb", test::sample_rig(1));
  const fs::path subject = test::sample_subject(1);
  const fs::path shots = fs::path(FACERIG_BINARY_DIR) / "studio-screenshots";
  // (Built with append: GCC 12 warns falsely on "'" + std::string.)
  std::string cmd = "node ";
  for (const std::string& arg : {std::string(FACERIG_SOURCE_DIR) + "/tests/studio/studio_e2e.mjs", std::string(FACERIG_CLI),
                                (dir / "sample.glb").string(), (subject / "neutral.ply").string(),
                                (subject / "neutral.landmarks.json").string(), shots.string()})
    cmd.append("'").append(arg).append("' ");
  const auto r = test::run_cli_command(cmd);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("all passed"), std::string::npos) << r.output;
  for (const char* s : {"loaded", "slider", "speaking", "landmarks"})
    EXPECT_GT(fs::file_size(shots / (std::string("studio-") + s + ".png")), 10000u) << s;
}
