# libFuzzer targets, one per reader (FACERIG_BUILD_FUZZ=ON; clang only). tools/fuzz.sh
# builds and runs them; tests/fuzz/fuzz_replay_test.cpp replays fuzz/corpus/ in the tests.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FACERIG_BUILD_FUZZ=ON needs clang and libFuzzer (libclang-rt-14-dev): "
                      "configure a separate build folder with CC=clang CXX=clang++")
endif()

# Every report is fatal, so libFuzzer stops and keeps the input.
set(FACERIG_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

# The library is what is fuzzed: sanitizers plus libFuzzer's coverage. Whatever links it
# (fuzzers, CLI, tests in this build folder) links the sanitizer runtimes.
foreach(stage ${FACERIG_STAGES})
  target_compile_options(facerig_${stage} PRIVATE ${FACERIG_SANITIZE} -fsanitize=fuzzer-no-link)
  target_link_options(facerig_${stage} INTERFACE ${FACERIG_SANITIZE})
endforeach()

# The entry functions, compiled once for all targets.
add_library(facerig_fuzz_entry OBJECT fuzz_entry.cpp)
target_link_libraries(facerig_fuzz_entry PUBLIC facerig)
target_compile_options(facerig_fuzz_entry PRIVATE ${FACERIG_WARNINGS} ${FACERIG_SANITIZE}
                       -fsanitize=fuzzer-no-link)

option(FACERIG_FUZZ_INSTRUMENT_PARSERS
       "Compile tinyobjloader and tinygltf from their headers into the fuzzers, instrumented" ON)
if(FACERIG_FUZZ_INSTRUMENT_PARSERS)
  target_sources(facerig_fuzz_entry PRIVATE instrumented_parsers.cpp)
  target_link_libraries(facerig_fuzz_entry PRIVATE tinyobjloader::tinyobjloader_double
                        TinyGLTF::TinyGLTF PkgConfig::STB)
  # Their undefined behaviour is printed but does not stop the fuzzer (tools/fuzz.sh lists it,
  # and what our code can prevent it guards against); their memory errors stop it.
  set_source_files_properties(instrumented_parsers.cpp PROPERTIES COMPILE_OPTIONS
                              "-w;-fsanitize-recover=undefined")
endif()

set(FACERIG_FUZZ_READERS obj ply glb landmarks pts ibug68 subject)
set(FACERIG_FUZZERS)
foreach(reader IN LISTS FACERIG_FUZZ_READERS)
  add_executable(${reader}_fuzz ${reader}_fuzz.cpp)
  target_compile_options(${reader}_fuzz PRIVATE ${FACERIG_WARNINGS} ${FACERIG_SANITIZE} -fsanitize=fuzzer)
  target_link_options(${reader}_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${reader}_fuzz PRIVATE facerig_fuzz_entry facerig)
  list(APPEND FACERIG_FUZZERS ${reader}_fuzz)
endforeach()
# `ninja facerig_fuzzers` builds them all without the CLI.
add_custom_target(facerig_fuzzers DEPENDS ${FACERIG_FUZZERS})

# Writes the GLB and landmark seeds of fuzz/corpus/ (run by hand: fuzz_make_seeds fuzz/corpus).
add_executable(fuzz_make_seeds EXCLUDE_FROM_ALL make_seeds.cpp)
target_compile_options(fuzz_make_seeds PRIVATE ${FACERIG_WARNINGS})
target_link_libraries(fuzz_make_seeds PRIVATE facerig)

# With FACERIG_BUILD_TESTS=ON in this build folder too, ctest also replays the corpus
# through the instrumented targets (the sanitizers then check the replay).
if(FACERIG_BUILD_TESTS)
  foreach(reader IN LISTS FACERIG_FUZZ_READERS)
    add_test(NAME fuzz_corpus_${reader}
             COMMAND ${reader}_fuzz -runs=0 -rss_limit_mb=2048 -timeout=10 ${CMAKE_SOURCE_DIR}/fuzz/corpus/${reader})
  endforeach()
endif()
