// A progress counter on the terminal (stderr); silent with --quiet or when not a tty.
#pragma once
#include <functional>
#include <string>

namespace facerig::app {

class Progress {
 public:
  Progress(std::string label, int total, bool quiet);
  ~Progress();
  void update(int done);
  /// For library calls that report progress(done, total): the total is taken from them.
  std::function<void(int, int)> callback() {
    return [this](int done, int total) {
      total_ = total;
      update(done);
    };
  }
  /// Ends the line now (before printing results), not at destruction.
  void done();

 private:
  std::string label_;
  int total_;
  bool show_;
  bool drawn_ = false;
};

}  // namespace facerig::app
