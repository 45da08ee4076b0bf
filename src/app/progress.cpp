#include "app/progress.h"

#include <cstdio>
#include <unistd.h>

namespace facerig::app {

Progress::Progress(std::string label, int total, bool quiet)
    : label_(std::move(label)), total_(total), show_(!quiet && isatty(fileno(stderr))) {}

Progress::~Progress() {
  if (drawn_) std::fputc('\n', stderr);
}

void Progress::done() {
  if (drawn_) std::fputc('\n', stderr);
  drawn_ = false;
  show_ = false;
}

void Progress::update(int done) {
  if (!show_ || total_ <= 0) return;
  const int width = 30;
  const int filled = done * width / total_;
  std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d", label_.c_str(), filled,
               "##############################", width - filled, "", done, total_);
  std::fflush(stderr);
  drawn_ = true;
}

}  // namespace facerig::app
