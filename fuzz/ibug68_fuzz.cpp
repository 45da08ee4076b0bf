// libFuzzer target: landmarks::parse_ibug68 (N x y z text). Run with tools/fuzz.sh ibug68.
#include "fuzz_entry.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  facerig::fuzz::quiet_logging();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return facerig::fuzz::fuzz_ibug68(data, size);
}
