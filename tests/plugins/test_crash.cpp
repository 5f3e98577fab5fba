// Test double for the evaluation-at-scale tests (never installed, never in the product's plugin
// folder): a stop criterion that kills its own process once, so a test can lose a worker in
// the middle of an episode without racing a signal against the worker's schedule.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include "qnav/plugin/register.hpp"
#include "qnav/stages/stop_criterion.hpp"

namespace {

// At its first decision, the first process to create `marker` (O_EXCL: exactly one, whatever
// the worker count) raises `signal`; every other decision stops the episode at once.
class CrashOnce final : public qnav::StopCriterion {
 public:
  static qnav::ParamList parameters() {
    return {qnav::required_param<std::string>("marker", "file whose creation claims the crash"),
            qnav::param<int>("signal", SIGKILL, "signal the claiming process raises").range(1, 64)};
  }
  CrashOnce(const qnav::Params& p, const qnav::PluginContext&)
      : marker_(p.get<std::string>("marker")), signal_(p.get_int("signal")) {}
  void reset(const qnav::ImageRGB&) override {}
  qnav::StopDecision decide(const qnav::StopInput&) override {
    const int fd = ::open(marker_.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
    if (fd >= 0) {
      ::close(fd);
      ::raise(signal_);
    }
    qnav::StopDecision d;
    d.stop = true;
    d.reason = "crash_once: stop";
    return d;
  }

 private:
  std::string marker_;
  int signal_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::StopCriterion, CrashOnce, "crash_once",
                     "test double: the first decision anywhere kills its process, once")
