// libFuzzer target: io::parse_ply (PLY, ASCII and binary). Run with tools/fuzz.sh ply.
#include "fuzz_entry.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return facerig::fuzz::fuzz_ply(data, size);
}
