#include "render/video.h"

#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "core/error.h"
#include "core/files.h"

namespace fs = std::filesystem;

namespace facerig::render {

double wav_seconds(const fs::path& path) {
  const std::string b = read_file(path);
  auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, b.data() + at, 4);
    return v;
  };
  if (b.size() < 12 || b.compare(0, 4, "RIFF") != 0 || b.compare(8, 4, "WAVE") != 0)
    throw file_error(path, "not a WAV file (no RIFF/WAVE header)");
  std::uint32_t byte_rate = 0;
  for (std::size_t at = 12; at + 8 <= b.size();) {
    const std::string id = b.substr(at, 4);
    const std::uint32_t size = u32(at + 4);
    if (id == "fmt " && at + 16 <= b.size()) byte_rate = u32(at + 8 + 8);
    if (id == "data") {
      if (byte_rate == 0) throw file_error(path, "WAV data before its format chunk");
      const std::uint64_t bytes = std::min<std::uint64_t>(size, b.size() - (at + 8));
      return double(bytes) / double(byte_rate);
    }
    at += 8 + size + (size & 1);
  }
  throw file_error(path, "WAV file without a data chunk");
}

namespace {
std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

VideoResult write_video(const fs::path& out, const rig::Rig& rig, const io::MorphAnimation& anim,
                        const VideoOptions& o, const std::function<void(int, int)>& progress) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  if (anim.times.empty()) throw Error("video: the animation has no keys");
  if (anim.weights.cols() != Eigen::Index(rig.shapes.size()))
    throw Error("video: the animation drives " + std::to_string(anim.weights.cols()) + " weights, the rig has " +
                std::to_string(rig.shapes.size()) + " shapes");
  if (!(o.fps > 0 && o.fps <= 240)) throw Error("video: fps must be above 0 and at most 240");
  if (std::system("ffmpeg -version >/dev/null 2>&1") != 0)
    throw Error("video: ffmpeg not found (tools/setup.sh installs it)");
  const double audio_s = o.audio.empty() ? 0.0 : wav_seconds(o.audio);
  const double t0 = anim.times.front();
  const double seconds = std::max(anim.times.back() - t0, audio_s);
  const int frames = std::max(1, int(std::lround(seconds * o.fps)));
  const int w = o.width + (o.width & 1), h = o.height + (o.height & 1);

  Renderer r(w, h);
  r.set_mesh(rig.neutral);
  // One camera for the whole video: framed on the neutral and every shape at full weight.
  Eigen::Matrix<double, 2, 3> box = bounds(rig.neutral.V);
  for (const auto& s : rig.shapes) {
    const auto b = bounds(rig.neutral.V + s.D);
    box.row(0) = box.row(0).cwiseMin(b.row(0));
    box.row(1) = box.row(1).cwiseMax(b.row(1));
  }
  const Camera cam = frame_camera(box, o.view, double(w) / double(h));

  const fs::path tmp = out.string() + ".tmp";
  const fs::path log = out.string() + ".ffmpeg.log";
  if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
  char fps[32];
  std::snprintf(fps, sizeof fps, "%.6g", o.fps);
  std::string cmd = "ffmpeg -y -loglevel error -f rawvideo -pix_fmt rgb24 -s " + std::to_string(w) + "x" +
                    std::to_string(h) + " -r " + fps + " -i -";
  if (!o.audio.empty()) cmd += " -i " + quote(o.audio.string());
  cmd += " -map 0:v";
  if (!o.audio.empty()) cmd += " -map 1:a -c:a aac -b:a 128k";
  cmd += " -c:v libx264 -preset veryfast -crf 20 -pix_fmt yuv420p -movflags +faststart -t " +
         std::to_string(double(frames) / o.fps) + " -f mp4 " + quote(tmp.string()) + " 2>" + quote(log.string());
  // An ffmpeg that dies early must not kill us with SIGPIPE: the write fails instead.
  struct IgnorePipe {
    void (*old)(int) = std::signal(SIGPIPE, SIG_IGN);
    ~IgnorePipe() { std::signal(SIGPIPE, old); }
  } ignore_pipe;
  FILE* pipe = popen(cmd.c_str(), "w");
  if (!pipe) throw Error("video: cannot start ffmpeg");
  VideoResult res;
  double render_ms = 0;
  bool broken = false;
  std::size_t seg = 0;
  for (int f = 0; f < frames && !broken; ++f) {
    const double t = t0 + f / o.fps;
    while (seg + 1 < anim.times.size() && anim.times[seg + 1] <= t) ++seg;
    Eigen::RowVectorXd wts = anim.weights.row(Eigen::Index(seg));
    if (seg + 1 < anim.times.size()) {
      const double a = (t - anim.times[seg]) / (anim.times[seg + 1] - anim.times[seg]);
      wts = (1 - a) * anim.weights.row(Eigen::Index(seg)) + a * anim.weights.row(Eigen::Index(seg + 1));
    }
    Eigen::MatrixXd V = rig.neutral.V;
    for (std::size_t k = 0; k < rig.shapes.size(); ++k)
      if (wts[Eigen::Index(k)] != 0) V += wts[Eigen::Index(k)] * rig.shapes[k].D;
    const auto tr = Clock::now();
    const Image im = r.draw(cam, V);
    render_ms += std::chrono::duration<double, std::milli>(Clock::now() - tr).count();
    broken = std::fwrite(im.pixels.data(), 1, im.pixels.size(), pipe) != im.pixels.size();
    if (progress) progress(f + 1, frames);
  }
  const int status = pclose(pipe);
  std::string complaint;
  if (std::ifstream in(log); in) complaint.assign(std::istreambuf_iterator<char>(in), {});
  std::error_code ec;
  fs::remove(log, ec);
  if (broken || status != 0 || !fs::exists(tmp)) {
    fs::remove(tmp, ec);
    throw Error(out.string() + ": ffmpeg failed" + (complaint.empty() ? std::string() : ": " + complaint));
  }
  fs::rename(tmp, out);
  res.frames = frames;
  res.seconds = double(frames) / o.fps;
  res.render_ms = render_ms;
  res.total_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_start).count();
  return res;
}

}  // namespace facerig::render
