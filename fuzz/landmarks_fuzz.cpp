// libFuzzer target: landmarks::parse_landmarks (facerig-48 JSON). Run with tools/fuzz.sh landmarks.
#include "fuzz_entry.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  facerig::fuzz::quiet_logging();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return facerig::fuzz::fuzz_landmarks(data, size);
}
