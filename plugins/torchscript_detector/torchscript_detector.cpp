// detector "torchscript": a user's own TorchScript export of a detector (YOLOE, YOLOv8,
// Mask R-CNN, ... wrapped to the contract below), loaded with torch::jit::load. No weights
// for the paper's YOLOE can be had here, so this is how a user runs the real one.
//
// The contract (docs/torchscript.md has export sketches):
//   input   one float tensor [1, 3, H, W], RGB, (pixel * scale - mean[c]) / std[c]; the frame
//           resized to input_size x input_size (bilinear), or at frame size when input_size is 0.
//   output  a tuple (or list) (boxes, scores, labels[, masks]) or a dict with those keys:
//             boxes  [N, 4] float, x0, y0, x1, y1 in input pixels (corners, not centre + size)
//             scores [N] float in [0, 1]
//             labels [N] int64, indices into `labels` (a YAML list) or `labels_file` (one name
//                    per line, line k is class k - 1)
//             masks  optional [N, H', W'] (or [N, 1, H', W']) float in [0, 1], covering the whole
//                    input image at any resolution
// Boxes are scaled back to frame pixels and clipped to the frame; detections below
// score_threshold are dropped. A mask is resized to the frame and thresholded at 0.5; without
// masks the mask is the box's pixels near its dominant depth (as the centernet detector makes
// it), and the box only (an empty mask) when there is no depth, as for the goal image.
// An output of another shape or type, or a label index outside the label list, is a
// qnav::Error naming the model file, the output and what was found.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "centernet_model.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/detector.hpp"
#include "torchscript_module.hpp"

namespace {

namespace ts = qnav::torchscript;

struct TorchScriptDetectorOptions {
  // The TorchScript file.
  std::string model;
  // Class names by label index, given inline ...
  std::vector<std::string> labels;
  // ... or as a file with one name per line.
  std::string labels_file;
  // Square network input in pixels; 0 feeds the frame at its own size.
  int input_size = 0;
  // Pixel values (0-255) are multiplied by this, then normalised per channel.
  double scale = 1.0 / 255.0;
  // Per-channel mean and standard deviation after scaling (one value for all channels or R, G, B).
  std::vector<double> mean = {0.0};
  std::vector<double> std = {1.0};
  // Detections less confident than this are dropped.
  double score_threshold = 0.25;
  // Depth masks (when the model gives none): box pixels within this many metres of the dominant depth.
  double mask_depth_band = 0.25;
  // LibTorch intra-op threads (process-wide).
  int threads = 1;
};

const char* const kContract =
    "a tuple (boxes [N, 4], scores [N], labels [N][, masks [N, H', W']]) or a dict with those keys";

std::vector<std::string> read_labels_file(const std::string& key, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw qnav::ConfigError(key + ": '" + path + "': no such file (one class name per line)");
  std::vector<std::string> names;
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    names.push_back(line);
  }
  while (!names.empty() && names.back().empty()) names.pop_back();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i].empty())
      throw qnav::ConfigError(key + ": '" + path + "' line " + std::to_string(i + 1) +
                              " is empty; line k names class k - 1, so every line up to the last needs a name");
  if (names.empty()) throw qnav::ConfigError(key + ": '" + path + "' holds no class names");
  return names;
}

// "3.5", "20", "0.125": a value as a user would write it.
std::string number(float x) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", double(x));
  return text;
}

// [1, 3, 1, 1] from a list of 1 or 3 values.
at::Tensor channel_tensor(const qnav::Params& p, const std::string& name) {
  const auto& v = p.get<std::vector<double>>(name);
  if (v.size() != 1 && v.size() != 3)
    throw qnav::ConfigError(p.key_path() + "." + name + ": " + qnav::to_yaml_text(v) + " has " +
                            std::to_string(v.size()) + " values; give 1 (all channels) or 3 (R, G, B)");
  std::vector<float> rgb = {float(v[0]), float(v[v.size() == 3 ? 1 : 0]), float(v[v.size() == 3 ? 2 : 0])};
  return torch::tensor(rgb).view({1, 3, 1, 1});
}

class TorchScriptDetector final : public qnav::Detector {
 public:
  static qnav::ParamList parameters() {
    const TorchScriptDetectorOptions d;
    return {
        qnav::required_param<std::string>("model", "TorchScript file of the detector (contract: docs/torchscript.md)"),
        qnav::param<std::vector<std::string>>("labels", d.labels, "class names by label index (or labels_file)"),
        qnav::param<std::string>("labels_file", d.labels_file, "file of class names, line k = label k - 1 (or labels)"),
        qnav::param<int>("input_size", d.input_size, "square network input in pixels (0: the frame's own size)")
            .range(0, 4096),
        qnav::param<double>("scale", d.scale, "pixel values 0-255 are multiplied by this before mean/std")
            .range(1e-6, 1e3),
        qnav::param<std::vector<double>>("mean", d.mean, "subtracted after scaling: one value or R, G, B")
            .range(-1e3, 1e3),
        qnav::param<std::vector<double>>("std", d.std, "divides after the mean: one value or R, G, B").range(1e-6, 1e6),
        qnav::param<double>("score_threshold", d.score_threshold, "keep detections at least this confident")
            .range(0.0, 1.0),
        qnav::param<double>("mask_depth_band", d.mask_depth_band,
                            "without model masks: box pixels within this many metres of the dominant depth")
            .range(0.01, 5.0),
        qnav::param<int>("threads", d.threads, "LibTorch intra-op threads (process-wide)").range(1, 64),
    };
  }

  TorchScriptDetector(const qnav::Params& p, const qnav::PluginContext&)
      : path_(p.get<std::string>("model")),
        key_(p.key_path()),
        input_size_(p.get_int("input_size")),
        scale_(p.get_double("scale")),
        threshold_(p.get_double("score_threshold")),
        band_(p.get_double("mask_depth_band")) {
    const auto& labels = p.get<std::vector<std::string>>("labels");
    const auto& labels_file = p.get<std::string>("labels_file");
    if (labels.empty() == labels_file.empty())
      throw qnav::ConfigError(key_ + ": set exactly one of labels (a list of class names) and labels_file (" +
                              (labels.empty() ? "neither is set" : "both are set") + ")");
    names_ = labels.empty() ? read_labels_file(key_ + ".labels_file", labels_file) : labels;
    names_from_ = labels.empty() ? "labels_file '" + labels_file + "'" : "labels";
    mean_ = channel_tensor(p, "mean");
    std_ = channel_tensor(p, "std");
    at::set_num_threads(p.get_int("threads"));
    module_ = ts::load_module(key_ + ".model", path_);
  }

  std::vector<qnav::Detection> detect(const qnav::DetectorInput& input) override {
    const qnav::ImageRGB& rgb = *input.rgb;
    if (rgb.empty()) return {};
    const cv::Mat frame(rgb.height, rgb.width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data.data()));
    cv::Mat image = frame;
    if (input_size_ > 0 && (rgb.width != input_size_ || rgb.height != input_size_))
      cv::resize(frame, image, cv::Size(input_size_, input_size_), 0, 0, cv::INTER_LINEAR);
    at::Tensor x = torch::from_blob(image.data, {1, image.rows, image.cols, 3}, torch::kUInt8)
                       .permute({0, 3, 1, 2})
                       .to(torch::kFloat)
                       .mul(scale_);
    x = ((x - mean_) / std_).contiguous();
    const std::string what = key_ + ": model '" + path_ + "'";
    const c10::IValue out = ts::run(module_, {x}, what + " on an input " + ts::shape_of(x));
    const auto parts = ts::unpack_output(out, {"boxes", "scores", "labels", "masks"}, 1, what, kContract);

    const at::Tensor boxes = tensor(parts[0], "boxes", "[N, 4] float (x0, y0, x1, y1 in input pixels)", what);
    const at::Tensor scores = tensor(parts[1], "scores", "[N] float in [0, 1]", what);
    const at::Tensor labels = tensor(parts[2], "labels", "[N] int64 label indices", what);
    const int64_t n = boxes.dim() > 0 ? boxes.size(0) : 0;
    auto expect = [&](bool ok, const at::Tensor& t, const std::string& name, const std::string& contract) {
      if (!ok)
        throw qnav::Error(what + ": output '" + name + "' is a " + ts::describe(t) + "; the contract expects " +
                          contract + " (docs/torchscript.md)");
    };
    expect(boxes.dim() == 2 && boxes.size(1) == 4 && boxes.is_floating_point(), boxes, "boxes",
           "[N, 4] float (x0, y0, x1, y1 in input pixels)");
    expect(scores.dim() == 1 && scores.size(0) == n && scores.is_floating_point(), scores, "scores",
           "[N] float with N = " + std::to_string(n) + " (the rows of boxes)");
    expect(labels.dim() == 1 && labels.size(0) == n && !labels.is_floating_point() &&
               labels.scalar_type() != torch::kBool,
           labels, "labels", "[N] int64 with N = " + std::to_string(n) + " (the rows of boxes)");
    at::Tensor masks;
    if (!parts[3].isNone()) {
      masks = tensor(parts[3], "masks", "[N, H', W'] float in [0, 1]", what);
      if (masks.dim() == 4 && masks.size(1) == 1) masks = masks.squeeze(1);
      expect(masks.dim() == 3 && masks.size(0) == n && masks.size(1) > 0 && masks.size(2) > 0 &&
                 (masks.is_floating_point() || masks.scalar_type() == torch::kBool),
             masks, "masks", "[N, H', W'] float in [0, 1] with N = " + std::to_string(n) + " (the rows of boxes)");
      masks = masks.to(torch::kFloat).contiguous();
    }

    const at::Tensor b = boxes.to(torch::kFloat).contiguous(), s = scores.to(torch::kFloat).contiguous();
    const at::Tensor l = labels.to(torch::kLong).contiguous();
    const auto ba = b.accessor<float, 2>();
    const auto sa = s.accessor<float, 1>();
    const auto la = l.accessor<int64_t, 1>();
    // Input pixels to frame pixels.
    const float sx = float(rgb.width) / float(image.cols), sy = float(rgb.height) / float(image.rows);
    std::vector<qnav::Detection> detections;
    for (int64_t i = 0; i < n; ++i) {
      const std::string row = " row " + std::to_string(i);
      if (la[i] < 0 || la[i] >= static_cast<int64_t>(names_.size()))
        throw qnav::Error(what + ": output 'labels'" + row + " is class " + std::to_string(la[i]) + ", outside the " +
                          std::to_string(names_.size()) + " names of " + names_from_ + " (0 to " +
                          std::to_string(names_.size() - 1) + ")");
      if (!(sa[i] >= 0.0f && sa[i] <= 1.0f))
        throw qnav::Error(what + ": output 'scores'" + row + " is " + number(sa[i]) +
                          "; the contract expects confidences in [0, 1] (apply the sigmoid inside the export)");
      if (!(ba[i][2] >= ba[i][0] && ba[i][3] >= ba[i][1]))
        throw qnav::Error(what + ": output 'boxes'" + row + " is (" + number(ba[i][0]) + ", " + number(ba[i][1]) +
                          ", " + number(ba[i][2]) + ", " + number(ba[i][3]) +
                          "), with x1 < x0 or y1 < y0; the contract expects corners x0, y0, x1, y1, "
                          "not centre and size");
      if (sa[i] < threshold_) continue;
      qnav::Detection d;
      d.x0 = std::clamp(ba[i][0] * sx, 0.0f, float(rgb.width));
      d.y0 = std::clamp(ba[i][1] * sy, 0.0f, float(rgb.height));
      d.x1 = std::clamp(ba[i][2] * sx, 0.0f, float(rgb.width));
      d.y1 = std::clamp(ba[i][3] * sy, 0.0f, float(rgb.height));
      if (d.x1 <= d.x0 || d.y1 <= d.y0) continue;  // wholly outside the frame
      d.label_id = static_cast<int>(la[i]);
      d.label = names_[la[i]];
      d.score = sa[i];
      if (masks.defined())
        d.mask = frame_mask(masks[i], rgb.width, rgb.height);
      else if (input.depth && !input.depth->empty())
        d.mask = qnav::centernet::depth_mask(d, *input.depth, band_);
      detections.push_back(std::move(d));
    }
    return detections;
  }

 private:
  static at::Tensor tensor(const c10::IValue& v, const std::string& name, const std::string& contract,
                           const std::string& what) {
    if (!v.isTensor())
      throw qnav::Error(what + ": output '" + name + "' is a " + ts::describe(v) + "; the contract expects " +
                        contract + " (docs/torchscript.md)");
    return v.toTensor();
  }

  // A model mask [H', W'] over the whole input, resized to the frame and thresholded at 0.5.
  static qnav::MaskImage frame_mask(const at::Tensor& m, int width, int height) {
    const at::Tensor c = m.contiguous();
    const cv::Mat view(int(c.size(0)), int(c.size(1)), CV_32F, const_cast<float*>(c.data_ptr<float>()));
    cv::Mat resized = view;
    if (view.cols != width || view.rows != height)
      cv::resize(view, resized, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
    qnav::MaskImage mask(width, height, 0);
    for (int v = 0; v < height; ++v) {
      const float* r = resized.ptr<float>(v);
      for (int u = 0; u < width; ++u)
        if (r[u] > 0.5f) *mask.at(u, v) = 255;
    }
    return mask;
  }

  std::string path_, key_;
  int input_size_;
  double scale_, threshold_, band_;
  std::vector<std::string> names_;
  std::string names_from_;
  at::Tensor mean_, std_;
  torch::jit::Module module_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::Detector, TorchScriptDetector, "torchscript",
                     "Your TorchScript detector export (YOLOE, YOLOv8, Mask R-CNN wrapped; docs/torchscript.md)")
