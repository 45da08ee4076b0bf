// What every verb does with its results: the files it wrote listed and printed at the end,
// the JSON report written beside them, and library errors rethrown naming the file.
#pragma once
#include <filesystem>
#include <string>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "core/error.h"

namespace facerig::app {

/// Prints "wrote PATH" on stdout for each path, in order.
void print_written(const std::vector<std::filesystem::path>& paths);

/// The files a verb wrote, in the order it wrote them.
struct Written {
  std::vector<std::filesystem::path> paths;

  void add(const std::filesystem::path& path) { paths.push_back(path); }
  void add(const std::vector<std::filesystem::path>& more) { paths.insert(paths.end(), more.begin(), more.end()); }
  /// Writes `report` to `path` (one space indent, all or nothing) and lists it; nothing
  /// when `path` is empty (the verb's --report was not given).
  void report(const std::filesystem::path& path, const nlohmann::ordered_json& report);
  /// print_written(paths); returns 0, the verb's exit status.
  int print() const;
};

/// Writes a JSON report: one space indent, a final newline, all or nothing.
void write_report(const std::filesystem::path& path, const nlohmann::ordered_json& report);

/// Runs `f`; a facerig::Error it throws comes back as "FILE: problem", naming the file whose
/// content the library call found wrong (library errors do not know the file's name).
template <class F>
decltype(auto) naming_file(const std::filesystem::path& file, F&& f) {
  try {
    return std::forward<F>(f)();
  } catch (const Error& e) {
    throw file_error(file, e.what());
  }
}

/// Runs `f`; a facerig::Error it throws comes back as "OPTION: problem", naming the command-line
/// option whose value the library call refused (library errors do not know option names).
template <class F>
decltype(auto) naming_option(const std::string& option, F&& f) {
  try {
    return std::forward<F>(f)();
  } catch (const Error& e) {
    throw Error(option + ": " + e.what());
  }
}

}  // namespace facerig::app
