#pragma once
// Progress over a known number of items: a bar with ETA on a terminal, plain lines otherwise.
#include <chrono>
#include <cstdio>
#include <string>

namespace qnav {

class Progress {
 public:
  Progress(std::string label, int total, std::FILE* out = stderr);
  // Marks one more item done; `note` is shown after the bar (e.g. the last episode's outcome).
  void tick(const std::string& note = "");
  void finish();

 private:
  std::string label_;
  int total_, done_ = 0;
  std::FILE* out_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace qnav
