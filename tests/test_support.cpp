#include "test_support.h"

#include "core/error.h"
#include "io/subject.h"
#include "rig/build.h"
#include <map>

#include <array>
#include <cstdio>
#include <mutex>
#include <cmath>
#include <fstream>
#include <sys/wait.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace facerig::test {
namespace fs = std::filesystem;

double worst(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) { return (A - B).rowwise().norm().maxCoeff(); }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

fs::path shared_data() {
  const fs::path p = fs::path(FACERIG_SOURCE_DIR).parent_path() / "shared" / "data";
  std::error_code ec;
  return fs::is_directory(p, ec) ? p : fs::path();
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(FACERIG_BINARY_DIR) / "test-scratch" / name;
  std::error_code ec;
  fs::remove_all(p, ec);
  fs::create_directories(p);
  return p;
}

CliResult run_cli(const std::string& args) { return run_cli_command(std::string("'") + FACERIG_CLI + "' " + args); }

CliResult run_cli_command(const std::string& command_line) {
  CliResult r;
  const std::string cmd = command_line + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

Eigen::MatrixXi grid_triangles(int n) {
  Eigen::MatrixXi F(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      const int a = y * n + x, b = a + 1, c = a + n, d = c + 1;
      F.row(f++) << a, b, d;
      F.row(f++) << a, d, c;
    }
  return F;
}

Mesh grid_mesh(int n) {
  Mesh m;
  m.V.resize(n * n, 3);
  m.TC.resize(n * n, 2);
  m.VC.resize(n * n, 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int i = y * n + x;
      m.V.row(i) << 10.0 * x + 0.125, 10.0 * y - 3.5, 2.0 * std::sin(x + 0.3 * y);
      m.TC.row(i) << x / double(n - 1), y / double(n - 1);
      m.VC.row(i) << x / double(n - 1), y / double(n - 1), 0.5;
    }
  m.F = grid_triangles(n);
  m.FTC = m.F;
  m.texture.width = m.texture.height = 8;
  m.texture.channels = 3;
  m.texture.pixels.resize(8 * 8 * 3);
  for (std::size_t i = 0; i < m.texture.pixels.size(); ++i)
    m.texture.pixels[i] = static_cast<std::uint8_t>((i * 37) % 256);
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n * n, 3);
  D.col(2).setConstant(1.5);
  D(0, 0) = -0.25;
  m.targets.push_back({"bump", D});
  m.units = "mm";
  return m;
}

fs::path sample_subject(unsigned seed) {
  // Generated once and reused by later test processes while the CLI binary is unchanged
  // (ctest runs each test in its own process). A lock file serialises the check, so
  // parallel tests never read a subject another process is still writing.
  static std::mutex mutex;
  static std::map<unsigned, fs::path> made;
  const std::lock_guard guard(mutex);
  if (auto it = made.find(seed); it != made.end()) return it->second;
  const fs::path dir = fs::path(FACERIG_BINARY_DIR) / "test-data" / ("sample-seed" + std::to_string(seed));
  std::error_code ec;
  fs::create_directories(dir.parent_path(), ec);
  const int lock = ::open((dir.parent_path() / ".sample.lock").c_str(), O_CREAT | O_RDWR, 0644);
  if (lock >= 0) ::flock(lock, LOCK_EX);
  const auto stamp_of_cli = std::to_string(fs::last_write_time(FACERIG_CLI, ec).time_since_epoch().count());
  std::string old;
  {
    std::ifstream in(dir / ".cli-stamp");
    std::getline(in, old);
  }
  if (old != stamp_of_cli || !fs::exists(dir / "subject.json", ec)) {
    fs::remove_all(dir, ec);
    const CliResult r = run_cli("sample --quiet --seed " + std::to_string(seed) + " -o '" + dir.string() + "'");
    if (r.exit_code != 0)
      ADD_FAILURE() << "facerig sample failed: " << r.output;
    else
      std::ofstream(dir / ".cli-stamp") << stamp_of_cli << "\n";
  }
  if (lock >= 0) {
    ::flock(lock, LOCK_UN);
    ::close(lock);
  }
  made[seed] = dir;
  return dir;
}

const rig::Rig& sample_rig(unsigned seed) {
  static std::mutex mutex;
  static std::map<unsigned, rig::Rig> rigs;
  const std::lock_guard guard(mutex);
  auto it = rigs.find(seed);
  if (it == rigs.end()) it = rigs.emplace(seed, rig::build_rig(io::read_subject(sample_subject(seed))).rig).first;
  return it->second;
}

}  // namespace facerig::test
