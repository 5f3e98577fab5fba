// observation_encoder and object_encoder "color_histogram": HSV colour histograms over a
// spatial grid, square-rooted and L2-normalised (the Hellinger kernel), so the cosine of two
// embeddings is the Bhattacharyya coefficient of their histograms. A classical descriptor
// that needs no learned weights: the paper's ResNet-18 (r^obs) and backbone RoI features
// (r^obj) have no weights to be had here; the `centernet_*` encoders use a pretrained trunk.
//  - observation encoder: the whole frame plus a grid x grid partition (r^obs, g^obs);
//  - object encoder: the detection's mask pixels (its box without a mask) plus a vertical
//    split into `rows` bands inside the box (a chair's seat and legs differ), one call per frame.
#include <algorithm>
#include <cmath>

#include "qnav/plugin/register.hpp"
#include "qnav/stages/encoders.hpp"

namespace {

struct HsvBins {
  int hue = 8, saturation = 3, value = 3;
  int size() const { return hue * saturation * value; }
  // Bin of one RGB pixel. Low-saturation (grey) pixels spread evenly over hue would blur
  // whites and greys into colours: they all go to hue bin 0 of their value row instead.
  int bin(const std::uint8_t* rgb) const {
    const float r = rgb[0] / 255.f, g = rgb[1] / 255.f, b = rgb[2] / 255.f;
    const float mx = std::max({r, g, b}), mn = std::min({r, g, b}), c = mx - mn;
    float h = 0;
    if (c > 1e-6f) {
      if (mx == r)
        h = std::fmod((g - b) / c + 6.f, 6.f);
      else if (mx == g)
        h = (b - r) / c + 2.f;
      else
        h = (r - g) / c + 4.f;
      h /= 6.f;
    }
    const float s = mx > 1e-6f ? c / mx : 0.f;
    const int hb = s < 0.15f ? 0 : std::min(hue - 1, static_cast<int>(h * hue));
    const int sb = std::min(saturation - 1, static_cast<int>(s * saturation));
    const int vb = std::min(value - 1, static_cast<int>(mx * value));
    return (hb * saturation + sb) * value + vb;
  }
};

qnav::ParamList bin_params() {
  using qnav::param;
  return {param<int>("hue_bins", 8, "hue bins").range(1, 64), param<int>("saturation_bins", 3, "saturation bins").range(1, 64),
          param<int>("value_bins", 3, "value bins").range(1, 64)};
}
qnav::ParamList with_bins(qnav::ParamList more) {
  qnav::ParamList all = bin_params();
  all.insert(all.end(), more.begin(), more.end());
  return all;
}
HsvBins bins_of(const qnav::Params& p) {
  return {p.get_int("hue_bins"), p.get_int("saturation_bins"), p.get_int("value_bins")};
}

// sqrt then L2 per block (each block weighs the same whatever its pixel count); an empty block
// stays zero.
void hellinger(std::vector<float>& h, int block) {
  for (size_t b0 = 0; b0 < h.size(); b0 += block) {
    double total = 0;
    for (int i = 0; i < block; ++i) total += h[b0 + i];
    if (total <= 0) continue;
    double norm = 0;
    for (int i = 0; i < block; ++i) norm += h[b0 + i] / total;
    for (int i = 0; i < block; ++i) h[b0 + i] = static_cast<float>(std::sqrt(h[b0 + i] / total / norm));
  }
  double n = 0;
  for (float x : h) n += static_cast<double>(x) * x;
  if (n > 0)
    for (float& x : h) x = static_cast<float>(x / std::sqrt(n));
}

class HistogramObservationEncoder final : public qnav::ObservationEncoder {
 public:
  static qnav::ParamList parameters() {
    return with_bins({qnav::param<int>("grid", 2, "grid x grid cells besides the whole frame").range(0, 16)});
  }
  HistogramObservationEncoder(const qnav::Params& p, const qnav::PluginContext&)
      : bins_(bins_of(p)), grid_(p.get_int("grid")) {}
  std::vector<float> encode(const qnav::ImageRGB& rgb) override {
    const int k = bins_.size();
    std::vector<float> h(static_cast<size_t>(k) * (1 + grid_ * grid_), 0.f);
    for (int v = 0; v < rgb.height; ++v)
      for (int u = 0; u < rgb.width; ++u) {
        const int b = bins_.bin(rgb.at(u, v));
        h[b] += 1;
        if (grid_ > 0) {
          const int cell = (v * grid_ / rgb.height) * grid_ + u * grid_ / rgb.width;
          h[static_cast<size_t>(k) * (1 + cell) + b] += 1;
        }
      }
    hellinger(h, k);
    return h;
  }

 private:
  HsvBins bins_;
  int grid_;
};

class HistogramObjectEncoder final : public qnav::ObjectEncoder {
 public:
  static qnav::ParamList parameters() {
    return with_bins({qnav::param<int>("rows", 2, "horizontal bands inside the box besides the whole object").range(0, 16),
                      qnav::param<bool>("use_mask", true, "count only mask pixels when the detection has a mask")});
  }
  HistogramObjectEncoder(const qnav::Params& p, const qnav::PluginContext&)
      : bins_(bins_of(p)), rows_(p.get_int("rows")), use_mask_(p.get<bool>("use_mask")) {}
  std::vector<std::vector<float>> encode(const qnav::ImageRGB& rgb, const std::vector<qnav::Detection>& dets) override {
    std::vector<std::vector<float>> out;
    out.reserve(dets.size());
    const int k = bins_.size();
    for (const auto& d : dets) {
      std::vector<float> h(static_cast<size_t>(k) * (1 + rows_), 0.f);
      const int u0 = std::clamp(static_cast<int>(d.x0), 0, rgb.width), u1 = std::clamp(static_cast<int>(std::ceil(d.x1)), 0, rgb.width);
      const int v0 = std::clamp(static_cast<int>(d.y0), 0, rgb.height), v1 = std::clamp(static_cast<int>(std::ceil(d.y1)), 0, rgb.height);
      const bool mask = use_mask_ && !d.mask.empty() && d.mask.width == rgb.width && d.mask.height == rgb.height;
      for (int v = v0; v < v1; ++v)
        for (int u = u0; u < u1; ++u) {
          if (mask && *d.mask.at(u, v) == 0) continue;
          const int b = bins_.bin(rgb.at(u, v));
          h[b] += 1;
          if (rows_ > 0) h[static_cast<size_t>(k) * (1 + (v - v0) * rows_ / std::max(1, v1 - v0)) + b] += 1;
        }
      hellinger(h, k);
      out.push_back(std::move(h));
    }
    return out;
  }

 private:
  HsvBins bins_;
  int rows_;
  bool use_mask_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::ObservationEncoder, HistogramObservationEncoder, "color_histogram",
                     "HSV colour histograms of the frame and a grid (Hellinger-normalised)")
QNAV_REGISTER_PLUGIN(qnav::ObjectEncoder, HistogramObjectEncoder, "color_histogram",
                     "HSV colour histograms of the object's mask pixels and bands (Hellinger-normalised)")
