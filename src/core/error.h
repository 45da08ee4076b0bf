// facerig's one error type: a message that names the file and the problem.
#pragma once
#include <filesystem>
#include <stdexcept>
#include <string>

namespace facerig {

/// Thrown for bad input and failed I/O. what() is complete and user-facing,
/// e.g. "scan.ply: face 12 uses vertex 900 but the mesh has 800 vertices".
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A result that was made but is not to be trusted (detected landmarks the fit doubts): the
/// CLI exits with status 3 instead of 1, the files it wrote stay for the user to mend.
struct UnsureError : Error {
  using Error::Error;
};

/// Error whose message is "FILE: problem".
inline Error file_error(const std::filesystem::path& file, const std::string& problem) {
  return Error(file.string() + ": " + problem);
}

}  // namespace facerig
