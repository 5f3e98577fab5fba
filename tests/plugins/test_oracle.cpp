// Test double: a plugin declared an oracle (it would read simulator ground truth).
#include "qnav/plugin/register.hpp"
#include "qnav/stages/stop_criterion.hpp"

namespace {
class OracleStop final : public qnav::StopCriterion {
 public:
  static qnav::ParamList parameters() { return {}; }
  OracleStop(const qnav::Params&, const qnav::PluginContext& ctx) : oracle_(ctx.oracle) {}
  void reset(const qnav::ImageRGB&) override {}
  qnav::StopDecision decide(const qnav::StopInput&) override {
    qnav::StopDecision d;
    d.stop = oracle_;
    return d;
  }

 private:
  bool oracle_;
};
}  // namespace

QNAV_REGISTER_ORACLE_PLUGIN(qnav::StopCriterion, OracleStop, "oracle_stop", "test double: an oracle")
