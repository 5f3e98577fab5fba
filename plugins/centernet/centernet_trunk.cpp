// observation_encoder "centernet_trunk": the CenterNet's MobileNetV3 backbone as a pretrained
// whole-frame encoder (the paper uses ResNet-18, whose weights no reachable package ships).
// The last backbone block (480 channels, stride 32) averaged over the frame and L2-normalised,
// so the memory graph's cosine similarity compares frames. Shares the detector's inference of
// the same frame through the model's cache.
#include <memory>

#include "centernet_model.hpp"
#include "plugin_options.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/encoders.hpp"

namespace {

class CenterNetTrunk final : public qnav::ObservationEncoder {
 public:
  static qnav::ParamList parameters() { return qnav::centernet::model_parameters(); }
  CenterNetTrunk(const qnav::Params& p, const qnav::PluginContext&) : model_(qnav::centernet::open_model(p)) {}
  std::vector<float> encode(const qnav::ImageRGB& rgb) override { return model_->embed_frame(rgb); }

 private:
  std::shared_ptr<qnav::centernet::CenterNetModel> model_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::ObservationEncoder, CenterNetTrunk, "centernet_trunk",
                     "CenterNet MobileNetV3 trunk, global-average-pooled, L2-normalised (480-d)")
