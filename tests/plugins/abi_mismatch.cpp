// Test double: a plugin as if compiled against headers of another ABI version.
#include "qnav/abi.hpp"
#undef QNAV_ABI_VERSION
#define QNAV_ABI_VERSION 999
#include "qnav/plugin/register.hpp"
#include "qnav/stages/stop_criterion.hpp"

namespace {
class StaleStop final : public qnav::StopCriterion {
 public:
  static qnav::ParamList parameters() { return {}; }
  StaleStop(const qnav::Params&, const qnav::PluginContext&) {}
  void reset(const qnav::ImageRGB&) override {}
  qnav::StopDecision decide(const qnav::StopInput&) override { return {}; }
};
}  // namespace

QNAV_REGISTER_PLUGIN(qnav::StopCriterion, StaleStop, "stale_stop", "test double: built against ABI 999")
