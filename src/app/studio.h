// facerig studio: a local web page over the library (three.js in the browser, cpp-httplib
// here). Every file it reads or writes lies in one workspace folder.
#pragma once
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace facerig::app {

struct StudioArgs {
  std::vector<std::filesystem::path> rigs;  // copied into WORKSPACE/rigs at start
  std::filesystem::path workspace = "studio-workspace";
  std::filesystem::path average;            // an average face for the caricature slider
  std::string host = "127.0.0.1";
  int port = 8080;                          // 0: any free port
  std::size_t max_upload_mb = 64;
  std::filesystem::path web;                // the page (default: the checkout's web/studio)
  std::filesystem::path three;              // three.js (default: tools/js/node_modules/three)
  bool quiet = false;
};

/// Serves until the process is stopped (or POST /api/shutdown from this machine).
int run_studio(const StudioArgs& args);

}  // namespace facerig::app
