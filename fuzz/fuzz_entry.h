// One entry per reader for the libFuzzer targets (fuzz/*_fuzz.cpp) and the corpus replay
// test (tests/fuzz/fuzz_replay_test.cpp). Each parses the bytes as its format does from
// memory, swallows facerig::Error (bad input is refused, which is fine), and on success
// checks what the reader promises. Anything else escapes: another exception type, an
// InvariantViolation, or a crash / sanitizer report.
#pragma once
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace facerig::fuzz {

/// A reader returned normally but broke its promise (e.g. a mesh failing validate_mesh).
struct InvariantViolation : std::logic_error {
  using std::logic_error::logic_error;
};

/// Turns logging off: the readers' warnings (e.g. an undecodable texture) would flood the
/// fuzzer's output and slow it down. The fuzz targets call it from LLVMFuzzerInitialize.
void quiet_logging();

/// Each returns 0 (libFuzzer's convention); throws only what is a bug.
int fuzz_obj(const std::uint8_t* data, std::size_t size);        // io::parse_obj
int fuzz_ply(const std::uint8_t* data, std::size_t size);        // io::parse_ply
int fuzz_glb(const std::uint8_t* data, std::size_t size);        // io::parse_glb
int fuzz_landmarks(const std::uint8_t* data, std::size_t size);  // landmarks::parse_landmarks
int fuzz_pts(const std::uint8_t* data, std::size_t size);        // landmarks::parse_pts
int fuzz_ibug68(const std::uint8_t* data, std::size_t size);     // landmarks::parse_ibug68
int fuzz_subject(const std::uint8_t* data, std::size_t size);    // io::parse_subject

using EntryFn = int (*)(const std::uint8_t*, std::size_t);

/// The readers by name, the name being the folder under fuzz/corpus/ and the target's
/// prefix (obj -> obj_fuzz).
struct Reader {
  std::string_view name;
  EntryFn entry;
};
const std::vector<Reader>& readers();

}  // namespace facerig::fuzz
