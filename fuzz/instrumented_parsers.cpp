// tinyobjloader's and tinygltf's implementations, compiled from their Debian headers into
// the fuzzers (FACERIG_FUZZ_INSTRUMENT_PARSERS, on by default): with the sanitizers and
// libFuzzer's coverage, a bad read inside them is reported where it happens and their
// branches guide the fuzzer. The executable's definitions take the place of the shared
// libraries' (same headers, same version, same configuration macros).
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>

#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
