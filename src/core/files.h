// Reading whole files and writing them so that no half-written file is ever left.
#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace facerig {

/// The whole file as bytes. Throws facerig::Error "PATH: cannot open (reason)".
std::string read_file(const std::filesystem::path& path);

/// Creates the parent folders of `path`, calls `write` with a temporary path in the
/// same folder, then renames it onto `path`. If `write` throws, the temporary file
/// is removed and the exception goes on: `path` is either complete or untouched.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

/// write_atomically for bytes already in memory.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

/// Lower-case extension with the dot (".obj"), "" when there is none.
std::string extension_of(const std::filesystem::path& path);

/// A bare file name safe to join to a folder a client names files in: letters, digits, '.',
/// '_', '-', not starting with '.', no "..", at most 128 characters (so no folder part).
bool is_plain_file_name(const std::string& name);

}  // namespace facerig
