// Reading whole files and writing them so that no half-written file is ever left.
#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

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

/// `text` made into a stem is_plain_file_name accepts: runs of other characters (and of '.')
/// become one '-', none at either end, at most `max_length` characters; "file" when nothing
/// is left. "Lee Perry-Smith's scan" -> "Lee-Perry-Smith-s-scan".
std::string plain_stem(std::string_view text, std::size_t max_length = 48);

/// `stem`, or the first of stem-2, stem-3, ... for which no file stem + e (e in `extensions`,
/// e.g. ".glb", ".landmarks.json") exists in `folder`: a new name that overwrites nothing.
std::string unused_stem(const std::filesystem::path& folder, const std::string& stem,
                        const std::vector<std::string>& extensions);

/// Orders names as people count: runs of digits compare by value ("face-7" < "face-10"),
/// the rest by character.
bool natural_less(std::string_view a, std::string_view b);

}  // namespace facerig
