// object_encoder "centernet_roi": the CenterNet trunk pooled inside each detection (paper:
// backbone features pooled in the box). RoIAlign-style bilinear samples on a 7x7 grid over the
// box, averaged over the samples on the detection's mask when it has one, L2-normalised. One
// call per frame; the trunk runs once per frame, shared with the detector through the cache.
#include <memory>

#include "centernet_model.hpp"
#include "plugin_options.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/encoders.hpp"

namespace {

class CenterNetRoi final : public qnav::ObjectEncoder {
 public:
  static qnav::ParamList parameters() { return qnav::centernet::model_parameters(); }
  CenterNetRoi(const qnav::Params& p, const qnav::PluginContext&) : model_(qnav::centernet::open_model(p)) {}
  std::vector<std::vector<float>> encode(const qnav::ImageRGB& rgb,
                                         const std::vector<qnav::Detection>& detections) override {
    return model_->embed_detections(rgb, detections);
  }

 private:
  std::shared_ptr<qnav::centernet::CenterNetModel> model_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::ObjectEncoder, CenterNetRoi, "centernet_roi",
                     "CenterNet MobileNetV3 trunk pooled in each detection's box or mask (480-d)")
