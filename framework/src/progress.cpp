#include "qnav/progress.hpp"

#include <unistd.h>

#include <cmath>

namespace qnav {

namespace {
std::string clock_text(double seconds) {
  const int s = static_cast<int>(std::lround(seconds));
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%dh%02dm", s / 3600, (s / 60) % 60);
  else std::snprintf(buf, sizeof buf, "%dm%02ds", s / 60, s % 60);
  return buf;
}
}  // namespace

Progress::Progress(std::string label, int total, std::FILE* out)
    : label_(std::move(label)), total_(total), out_(out), tty_(isatty(fileno(out)) != 0),
      start_(std::chrono::steady_clock::now()) {}

void Progress::tick(const std::string& note) {
  ++done_;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double eta = done_ > 0 ? elapsed / done_ * (total_ - done_) : 0.0;
  if (tty_) {
    const int width = 30, filled = total_ > 0 ? width * done_ / total_ : width;
    std::fprintf(out_, "\r%s [%s%s] %d/%d  %s elapsed, ETA %s  %-40.40s", label_.c_str(), std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), done_, total_, clock_text(elapsed).c_str(),
                 clock_text(eta).c_str(), note.c_str());
  } else {
    std::fprintf(out_, "%s %d/%d (%s elapsed, ETA %s) %s\n", label_.c_str(), done_, total_, clock_text(elapsed).c_str(),
                 clock_text(eta).c_str(), note.c_str());
  }
  std::fflush(out_);
}

void Progress::finish() {
  if (tty_) std::fprintf(out_, "\n");
  std::fflush(out_);
}

}  // namespace qnav
