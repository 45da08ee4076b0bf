// libFuzzer target: io::parse_glb (GLB bytes, texture decoding on). Run with tools/fuzz.sh glb.
#include "fuzz_entry.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  facerig::fuzz::quiet_logging();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return facerig::fuzz::fuzz_glb(data, size);
}
