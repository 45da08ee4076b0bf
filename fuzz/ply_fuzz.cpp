// libFuzzer target: io::parse_ply (PLY, ASCII and binary). Run with tools/fuzz.sh ply.
#include "fuzz_entry.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  facerig::fuzz::quiet_logging();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return facerig::fuzz::fuzz_ply(data, size);
}
