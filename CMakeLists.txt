cmake_minimum_required(VERSION 3.25)
project(facerig VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(FACERIG_BUILD_TESTS "Build the unit tests" ON)
option(FACERIG_BUILD_BENCH "Build the benchmarks" ON)
option(FACERIG_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

# Every dependency comes from Debian (tools/setup.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
# PNG writing: libpng at zlib's fastest level (five times stb_image_write's speed).
find_package(PNG REQUIRED)
# Offscreen OpenGL: libepoxy loads GL and EGL (Mesa's surfaceless platform here).
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
# Speech: espeak-ng's C API (synthesis and phoneme events).
pkg_check_modules(ESPEAK REQUIRED IMPORTED_TARGET espeak-ng)
# Recorded voices: reading WAV, FLAC and Ogg (libsndfile) at any rate (libsamplerate).
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(SAMPLERATE REQUIRED IMPORTED_TARGET samplerate)

set(FACERIG_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wno-missing-field-initializers)

# The template data file is compiled in, so the CLI works from any folder.
set(FACERIG_TEMPLATE_JSON ${CMAKE_SOURCE_DIR}/data/template/facerig48-template.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FACERIG_TEMPLATE_JSON})
file(READ ${FACERIG_TEMPLATE_JSON} FACERIG_TEMPLATE_TEXT)
configure_file(${CMAKE_SOURCE_DIR}/cmake/template_data.h.in ${CMAKE_BINARY_DIR}/generated/template_data.h @ONLY)
# The phoneme-to-viseme tables, compiled in likewise.
set(FACERIG_VISEME_JSON ${CMAKE_SOURCE_DIR}/data/speech/visemes.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FACERIG_VISEME_JSON})
file(READ ${FACERIG_VISEME_JSON} FACERIG_VISEME_TEXT)
configure_file(${CMAKE_SOURCE_DIR}/cmake/viseme_table.h.in ${CMAKE_BINARY_DIR}/generated/viseme_table.h @ONLY)

# Where the 68 iBUG points lie on the template, compiled in likewise.
set(FACERIG_IBUG68_JSON ${CMAKE_SOURCE_DIR}/data/template/ibug68.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FACERIG_IBUG68_JSON})
file(READ ${FACERIG_IBUG68_JSON} FACERIG_IBUG68_TEXT)
configure_file(${CMAKE_SOURCE_DIR}/cmake/ibug68_layout_data.h.in ${CMAKE_BINARY_DIR}/generated/ibug68_layout_data.h @ONLY)

# libfacerig: one static library per stage (src/<stage>/), each linking only the stages it
# uses, in data-flow order (the README's layout table). Each stage is also linked on its own
# as a shared library with --no-undefined (facerig_<stage>_linkcheck, built with `all`), so a
# stage that calls into one it does not declare, a later one above all, is a link error.
set(FACERIG_STAGES)
function(facerig_stage name)
  cmake_parse_arguments(S "" "" "STAGES;PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cpp)
  add_library(facerig_${name} STATIC ${sources})
  target_include_directories(facerig_${name} PUBLIC ${CMAKE_SOURCE_DIR}/src PRIVATE ${CMAKE_BINARY_DIR}/generated)
  target_compile_options(facerig_${name} PRIVATE ${FACERIG_WARNINGS})
  target_compile_definitions(facerig_${name} PUBLIC FACERIG_VERSION="${PROJECT_VERSION}")
  set_target_properties(facerig_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  list(TRANSFORM S_STAGES PREPEND facerig_)
  target_link_libraries(facerig_${name} PUBLIC ${S_STAGES} Eigen3::Eigen nlohmann_json::nlohmann_json spdlog::spdlog
                        ${S_PUBLIC} PRIVATE ${S_PRIVATE})
  if(NOT FACERIG_BUILD_FUZZ)  # the sanitizer runtimes are the executables' to link
    add_library(facerig_${name}_linkcheck SHARED ${CMAKE_SOURCE_DIR}/cmake/linkcheck.cpp)
    target_link_libraries(facerig_${name}_linkcheck PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,facerig_${name}>")
    target_link_options(facerig_${name}_linkcheck PRIVATE -Wl,--no-undefined)
  endif()
  set(FACERIG_STAGES ${FACERIG_STAGES} ${name} PARENT_SCOPE)
endfunction()

facerig_stage(core PRIVATE PkgConfig::STB PNG::PNG)
facerig_stage(geometry STAGES core PRIVATE embree nanoflann::nanoflann TBB::tbb)
facerig_stage(landmarks STAGES core geometry)
# io::Subject still carries a landmark detector callback and builds each capture's BVH: io
# uses geometry and landmarks (issue 17 leaves that to the correspondence rewrite).
facerig_stage(io STAGES core geometry landmarks PRIVATE TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader_double)
facerig_stage(template STAGES core)
facerig_stage(align STAGES core geometry landmarks template PRIVATE nanoflann::nanoflann)
facerig_stage(correspond STAGES core io landmarks geometry template align PRIVATE TBB::tbb)
facerig_stage(rig STAGES core io landmarks geometry align correspond)
facerig_stage(transfer STAGES core geometry align rig)
facerig_stage(speech STAGES core io landmarks rig transfer PRIVATE PkgConfig::ESPEAK PkgConfig::SNDFILE PkgConfig::SAMPLERATE)
facerig_stage(caricature STAGES core geometry align)
facerig_stage(reconstruct STAGES core io landmarks geometry align correspond rig caricature PRIVATE TBB::tbb)
facerig_stage(render STAGES core io rig caricature PRIVATE PkgConfig::EPOXY PkgConfig::STB)
facerig_stage(sample STAGES core geometry landmarks io)

# The umbrella: every stage (tests, benchmarks and fuzzers link this).
add_library(facerig INTERFACE)
list(TRANSFORM FACERIG_STAGES PREPEND facerig_ OUTPUT_VARIABLE FACERIG_STAGE_TARGETS)
target_link_libraries(facerig INTERFACE ${FACERIG_STAGE_TARGETS})

# The studio's HTTP server (cpp-httplib: its pkg-config flags, or the ABI mismatches).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# The CLI: one translation unit includes CLI11 (it is slow to compile).
file(GLOB FACERIG_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/app/*.cpp ${CMAKE_SOURCE_DIR}/src/app/verbs/*.cpp)
add_executable(facerig_cli ${FACERIG_APP_SOURCES})
set_target_properties(facerig_cli PROPERTIES OUTPUT_NAME facerig)
target_compile_options(facerig_cli PRIVATE ${FACERIG_WARNINGS})
target_link_libraries(facerig_cli PRIVATE facerig CLI11::CLI11 PkgConfig::HTTPLIB TBB::tbb)
# The studio finds its page and three.js in the checkout unless told otherwise.
target_compile_definitions(facerig_cli PRIVATE FACERIG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

if(FACERIG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FACERIG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(FACERIG_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
