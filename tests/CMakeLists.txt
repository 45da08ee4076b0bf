find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB FACERIG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*_test.cpp)
add_executable(facerig_tests ${FACERIG_TEST_SOURCES} test_support.cpp ${CMAKE_SOURCE_DIR}/fuzz/fuzz_entry.cpp)
target_include_directories(facerig_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(facerig_tests PRIVATE ${FACERIG_WARNINGS})
target_link_libraries(facerig_tests PRIVATE facerig GTest::gtest_main PkgConfig::HTTPLIB)
# Tests find the CLI, the shared data and their scratch space through these.
target_compile_definitions(facerig_tests PRIVATE
  FACERIG_CLI="$<TARGET_FILE:facerig_cli>"
  FACERIG_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FACERIG_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(facerig_tests facerig_cli)
gtest_discover_tests(facerig_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
