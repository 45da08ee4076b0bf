// Helpers shared by the tests: shared-data lookup, scratch folders, running the CLI.
#pragma once
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>

#include "core/mesh.h"
#include "rig/rig.h"

namespace facerig::test {


/// ../shared/data beside the checkout, or an empty path when it is absent.
std::filesystem::path shared_data();

/// A fresh, empty scratch folder for one test (under the build folder).
std::filesystem::path scratch(const std::string& name);

struct CliResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

/// Runs the facerig CLI with `args` (a shell-quoted argument string).
CliResult run_cli(const std::string& args);

/// Runs any shell command line, output captured.
CliResult run_cli_command(const std::string& command_line);

/// The largest distance between corresponding rows of A and B (#V by 3 each).
double worst(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

/// The message of the facerig::Error `f` throws, or "" when it throws none.
std::string error_of(const std::function<void()>& f);

/// The triangles of an n by n grid of vertices numbered row by row (y * n + x), two per
/// square, counter-clockwise seen from +z.
Eigen::MatrixXi grid_triangles(int n);

/// A small test mesh: an n by n grid (a bumpy sheet, mm), per-vertex UVs, vertex
/// colours, an 8x8 RGB texture, and one morph target "bump".
Mesh grid_mesh(int n = 6);

/// A sample subject (`facerig sample --seed N`), generated once per test run.
std::filesystem::path sample_subject(unsigned seed = 1);

/// The rig built from sample_subject(seed), once per test process.
const rig::Rig& sample_rig(unsigned seed = 1);

}  // namespace facerig::test

/// Skips the test with a clear message when ../shared/data/<sub> is absent.
#define FACERIG_REQUIRE_SHARED(sub)                                                    \
  do {                                                                                 \
    if (facerig::test::shared_data().empty() ||                                        \
        !std::filesystem::exists(facerig::test::shared_data() / (sub)))                \
      GTEST_SKIP() << "skipped: ../shared/data/" << (sub) << " not found";             \
  } while (0)
