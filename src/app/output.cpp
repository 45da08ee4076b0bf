#include "app/output.h"

#include <cstdio>

#include "core/files.h"

namespace facerig::app {

void print_written(const std::vector<std::filesystem::path>& paths) {
  for (const auto& p : paths) std::printf("wrote %s\n", p.string().c_str());
}

void write_report(const std::filesystem::path& path, const nlohmann::ordered_json& report) {
  write_file_atomically(path, report.dump(1) + "\n");
}

void Written::report(const std::filesystem::path& path, const nlohmann::ordered_json& report) {
  if (path.empty()) return;
  write_report(path, report);
  paths.push_back(path);
}

int Written::print() const {
  print_written(paths);
  return 0;
}

}  // namespace facerig::app
