// libFuzzer target: io::parse_subject (subject.json). Run with tools/fuzz.sh subject.
#include "fuzz_entry.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  facerig::fuzz::quiet_logging();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return facerig::fuzz::fuzz_subject(data, size);
}
