#include "centernet_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <numeric>

#include "qnav/error.hpp"
#include "qnav/types/label.hpp"

namespace qnav::centernet {

namespace fs = std::filesystem;

namespace {

// Node names of the human-models graph: the input, the two head outputs the decoding reads
// (the graph's own `tower_0/detections` has the 512 input's 128x128 grid folded into its
// constants, so qnav decodes the heads itself), and the signature input size it was built at.
constexpr const char* kHeatmapNode = "tower_0/keypoints";
constexpr const char* kSizesNode = "tower_0/wh";
constexpr int kTopK = 100;  // peaks the graph's TopKV2 keeps before NMS

FeatureMap feature_map(const tfjs::HostTensor& t, const std::string& node, const fs::path& file) {
  if (t.shape.size() != 4 || t.shape[0] != 1)
    throw Error(file.string() + ": node '" + node + "' is not a [1, h, w, c] feature map");
  FeatureMap m;
  m.height = static_cast<int>(t.shape[1]);
  m.width = static_cast<int>(t.shape[2]);
  m.channels = static_cast<int>(t.shape[3]);
  m.data = t.data;
  return m;
}

// tf.image.resizeBilinear as human's JS calls it (align_corners = false, half_pixel_centers =
// false): source = destination * in / out. Values stay 0-255: the graph has no normalisation
// op and was trained on raw pixel values.
std::vector<float> resize_legacy(const ImageRGB& rgb, int size) {
  std::vector<float> out(static_cast<size_t>(size) * size * 3);
  const float sy = static_cast<float>(rgb.height) / size, sx = static_cast<float>(rgb.width) / size;
  for (int y = 0; y < size; ++y) {
    const float fy = y * sy;
    const int y0 = static_cast<int>(fy), y1 = std::min(y0 + 1, rgb.height - 1);
    const float wy = fy - y0;
    for (int x = 0; x < size; ++x) {
      const float fx = x * sx;
      const int x0 = static_cast<int>(fx), x1 = std::min(x0 + 1, rgb.width - 1);
      const float wx = fx - x0;
      const std::uint8_t *a = rgb.at(x0, y0), *b = rgb.at(x1, y0), *c = rgb.at(x0, y1), *d = rgb.at(x1, y1);
      float* o = &out[(static_cast<size_t>(y) * size + x) * 3];
      for (int k = 0; k < 3; ++k) {
        const float top = a[k] + (b[k] - a[k]) * wx, bottom = c[k] + (d[k] - c[k]) * wx;
        o[k] = top + (bottom - top) * wy;
      }
    }
  }
  return out;
}

std::uint64_t fnv1a(const std::vector<std::uint8_t>& bytes, int width, int height) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](std::uint8_t b) {
    h ^= b;
    h *= 1099511628211ull;
  };
  for (int v : {width, height})
    for (int k = 0; k < 4; ++k) mix(static_cast<std::uint8_t>(v >> (8 * k)));
  for (std::uint8_t b : bytes) mix(b);
  return h;
}

}  // namespace

const std::vector<std::string>& coco_labels() { return qnav::coco80_labels(); }

fs::path default_model_path() {
  std::vector<fs::path> candidates;
  if (const char* dir = std::getenv("QNAV_MODEL_DIR"); dir && *dir)
    candidates.push_back(fs::path(dir) / "centernet" / "centernet.json");
  candidates.emplace_back(QNAV_CENTERNET_SOURCE_MODEL);
  candidates.emplace_back(QNAV_CENTERNET_INSTALLED_MODEL);
  std::string searched;
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c)) return c;
    searched += "\n  " + c.string();
  }
  throw Error(
      "the CenterNet model (centernet.json + centernet.bin) is not installed; run `bash scripts/models.sh` "
      "in the qnav source tree, or set `model:` to its path. Searched:" +
      searched);
}

fs::path resolve_model_path(const std::string& configured) {
  return configured.empty() ? default_model_path() : fs::path(configured);
}

CenterNetModel::CenterNetModel(const fs::path& model_json, int input_size)
    : graph_(model_json), input_size_(input_size) {
  if (input_size <= 0 || input_size % 32 != 0)
    throw Error(model_json.string() + ": input size " + std::to_string(input_size) +
                " is not a positive multiple of 32 (the backbone's stride)");
  if (graph_.input_names().size() != 1)
    throw Error(model_json.string() + ": expected one input, found " + std::to_string(graph_.input_names().size()));
  input_name_ = graph_.input_names()[0];
  const auto shape = graph_.input_shape(input_name_);
  if (shape.size() != 4 || shape[1] <= 0)
    throw Error(model_json.string() + ": input '" + input_name_ + "' is not [1, h, w, 3]");
  const std::int64_t built = shape[1];
  // The converter folded each upsampling's target size (2x the coarser map) into a constant
  // for the size the graph was built at; scale them so the network runs at `input_size`.
  for (const auto& node : graph_.nodes()) {
    if (node.op != "ResizeBilinear" || node.inputs.size() < 2) continue;
    tfjs::HostTensor size = graph_.constant(node.inputs[1]);
    for (float& v : size.data) {
      const auto scaled = static_cast<std::int64_t>(v) * input_size;
      if (scaled % built != 0)
        throw Error(model_json.string() + ": input size " + std::to_string(input_size) + " does not scale resize '" +
                    node.name + "' to whole pixels");
      v = static_cast<float>(scaled / built);
    }
    graph_.set_constant(node.inputs[1], size);
  }
}

std::shared_ptr<CenterNetModel> CenterNetModel::shared(const fs::path& model_json, int input_size) {
  static std::mutex mutex;
  static std::map<std::pair<std::string, int>, std::weak_ptr<CenterNetModel>> models;
  std::error_code ec;
  fs::path canonical = fs::weakly_canonical(model_json, ec);
  if (ec) canonical = model_json;
  const auto key = std::make_pair(canonical.string(), input_size);
  std::lock_guard<std::mutex> lock(mutex);
  if (auto existing = models[key].lock()) return existing;
  auto model = std::make_shared<CenterNetModel>(model_json, input_size);
  models[key] = model;
  return model;
}

std::shared_ptr<const FrameOutputs> CenterNetModel::infer(const ImageRGB& rgb) const {
  if (rgb.empty() || rgb.width <= 0 || rgb.height <= 0)
    throw Error(path().string() + ": empty image given to CenterNet");
  const std::uint64_t hash = fnv1a(rgb.data, rgb.width, rgb.height);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = cache_.begin(); it != cache_.end(); ++it) {
      if (it->hash == hash && it->width == rgb.width && it->height == rgb.height && it->pixels == rgb.data) {
        cache_.splice(cache_.begin(), cache_, it);
        ++hits_;
        return cache_.front().outputs;
      }
    }
  }
  // The network runs outside the lock: two threads with different frames run in parallel.
  tfjs::HostTensor input = tfjs::HostTensor::floats({1, input_size_, input_size_, 3}, resize_legacy(rgb, input_size_));
  const auto out = graph_.run({{input_name_, std::move(input)}}, {kHeatmapNode, kSizesNode, kTrunkNode});
  auto frame = std::make_shared<FrameOutputs>();
  frame->image_width = rgb.width;
  frame->image_height = rgb.height;
  frame->input_size = input_size_;
  frame->heatmap = feature_map(out[0], kHeatmapNode, path());
  frame->sizes = feature_map(out[1], kSizesNode, path());
  frame->trunk = feature_map(out[2], kTrunkNode, path());
  std::lock_guard<std::mutex> lock(mutex_);
  ++inferences_;
  cache_.push_front({hash, rgb.width, rgb.height, rgb.data, frame});
  if (static_cast<int>(cache_.size()) > kCacheFrames) cache_.pop_back();
  return frame;
}

std::vector<Box> CenterNetModel::detect(const ImageRGB& rgb, const DecodeOptions& options) const {
  return decode(*infer(rgb), options);
}

std::vector<float> CenterNetModel::embed_frame(const ImageRGB& rgb) const {
  const auto frame = infer(rgb);
  const FeatureMap& t = frame->trunk;
  std::vector<float> v(static_cast<size_t>(t.channels), 0.0f);
  for (size_t i = 0; i < t.data.size(); ++i) v[i % t.channels] += t.data[i];
  l2_normalise(v);
  return v;
}

std::vector<std::vector<float>> CenterNetModel::embed_detections(const ImageRGB& rgb,
                                                                 const std::vector<Detection>& detections) const {
  std::vector<std::vector<float>> out;
  if (detections.empty()) return out;
  const auto frame = infer(rgb);
  for (const auto& d : detections) out.push_back(pool_box(frame->trunk, frame->input_size, rgb.width, rgb.height, d));
  return out;
}

int CenterNetModel::inferences() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return inferences_;
}
int CenterNetModel::cache_hits() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return hits_;
}
void CenterNetModel::clear_cache() const {
  std::lock_guard<std::mutex> lock(mutex_);
  cache_.clear();
}

float iou(const Box& a, const Box& b) {
  const float w = std::max(0.0f, std::min(a.x1, b.x1) - std::max(a.x0, b.x0));
  const float h = std::max(0.0f, std::min(a.y1, b.y1) - std::max(a.y0, b.y0));
  const float inter = w * h;
  const float uni = (a.x1 - a.x0) * (a.y1 - a.y0) + (b.x1 - b.x0) * (b.y1 - b.y0) - inter;
  return uni > 0 ? inter / uni : 0.0f;
}

std::vector<Box> nms_per_class(std::vector<Box> boxes, double iou_threshold, int max_boxes) {
  std::stable_sort(boxes.begin(), boxes.end(), [](const Box& a, const Box& b) { return a.score > b.score; });
  std::vector<Box> kept;
  for (const Box& b : boxes) {
    if (static_cast<int>(kept.size()) >= max_boxes) break;
    bool suppressed = false;
    for (const Box& k : kept)
      if (k.class_id == b.class_id && iou(k, b) > iou_threshold) {
        suppressed = true;
        break;
      }
    if (!suppressed) kept.push_back(b);
  }
  return kept;
}

std::vector<Box> decode(const FrameOutputs& f, const DecodeOptions& options) {
  const FeatureMap& heat = f.heatmap;
  const FeatureMap& wh = f.sizes;
  if (wh.height != heat.height || wh.width != heat.width || wh.channels != 4)
    throw Error("CenterNet outputs disagree: heatmap " + std::to_string(heat.height) + "x" +
                std::to_string(heat.width) + ", sizes " + std::to_string(wh.height) + "x" + std::to_string(wh.width) +
                "x" + std::to_string(wh.channels));
  const int H = heat.height, W = heat.width, C = heat.channels;
  auto at = [&](int y, int x, int c) { return heat.data[(static_cast<size_t>(y) * W + x) * C + c]; };
  struct Peak {
    float score;
    int y, x, c;
  };
  std::vector<Peak> peaks;
  const float thr = static_cast<float>(options.score_threshold);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < C; ++c) {
        const float v = at(y, x, c);
        if (v < thr) continue;
        bool peak = true;  // equal to its 3x3 max (windows clipped at the border, as SAME pooling)
        for (int dy = -1; dy <= 1 && peak; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int yy = y + dy, xx = x + dx;
            if (yy < 0 || yy >= H || xx < 0 || xx >= W) continue;
            if (at(yy, xx, c) > v) {
              peak = false;
              break;
            }
          }
        if (peak) peaks.push_back({v, y, x, c});
      }
  std::stable_sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) { return a.score > b.score; });
  if (peaks.size() > static_cast<size_t>(kTopK)) peaks.resize(kTopK);
  // Cell (x, y) is the input pixel (stride * x, stride * y), as the graph's decoding has it;
  // the sizes are input pixels to the box's edges.
  const float stride = static_cast<float>(f.input_size) / W;
  const float sx = static_cast<float>(f.image_width) / f.input_size,
              sy = static_cast<float>(f.image_height) / f.input_size;
  std::vector<Box> boxes;
  for (const Peak& p : peaks) {
    const float* d = &wh.data[(static_cast<size_t>(p.y) * W + p.x) * 4];
    const float cx = stride * p.x, cy = stride * p.y;
    Box b;
    b.x0 = std::clamp((cx - d[0]) * sx, 0.0f, static_cast<float>(f.image_width));
    b.y0 = std::clamp((cy - d[1]) * sy, 0.0f, static_cast<float>(f.image_height));
    b.x1 = std::clamp((cx + d[2]) * sx, 0.0f, static_cast<float>(f.image_width));
    b.y1 = std::clamp((cy + d[3]) * sy, 0.0f, static_cast<float>(f.image_height));
    b.class_id = p.c;
    b.score = p.score;
    if (b.x1 - b.x0 >= 1.0f && b.y1 - b.y0 >= 1.0f) boxes.push_back(b);
  }
  return nms_per_class(std::move(boxes), options.nms_iou, options.max_detections);
}

MaskImage depth_mask(const Detection& box, const DepthImage& depth, double band) {
  const int u0 = std::clamp(static_cast<int>(std::floor(box.x0)), 0, depth.width);
  const int u1 = std::clamp(static_cast<int>(std::ceil(box.x1)), 0, depth.width);
  const int v0 = std::clamp(static_cast<int>(std::floor(box.y0)), 0, depth.height);
  const int v1 = std::clamp(static_cast<int>(std::ceil(box.y1)), 0, depth.height);
  auto valid = [](float d) { return std::isfinite(d) && d > 0.0f; };
  // The dominant depth is sought in the box's central half, where the object is most likely
  // to be in front of whatever the box corners catch (wall, floor).
  const int cu0 = u0 + (u1 - u0) / 4, cu1 = u1 - (u1 - u0) / 4, cv0 = v0 + (v1 - v0) / 4, cv1 = v1 - (v1 - v0) / 4;
  // Half-band bins; the dominant depth is the median of the three neighbouring bins (1.5 bands in
  // all) that hold the most readings, so an object straddling a bin edge still wins.
  const double bin = band / 2;
  std::map<long, std::vector<float>> bins;
  for (int v = cv0; v < cv1; ++v)
    for (int u = cu0; u < cu1; ++u) {
      const float d = *depth.at(u, v);
      if (valid(d)) bins[static_cast<long>(std::floor(d / bin))].push_back(d);
    }
  if (bins.empty()) return {};
  auto count = [&](long b) {
    auto it = bins.find(b);
    return it == bins.end() ? size_t{0} : it->second.size();
  };
  long best = bins.begin()->first;
  size_t best_count = 0;
  for (const auto& [b, readings] : bins) {
    const size_t c = count(b - 1) + readings.size() + count(b + 1);
    if (c > best_count) {
      best = b;
      best_count = c;
    }
  }
  std::vector<float> near;
  for (long b = best - 1; b <= best + 1; ++b)
    if (auto it = bins.find(b); it != bins.end()) near.insert(near.end(), it->second.begin(), it->second.end());
  std::nth_element(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(near.size() / 2), near.end());
  const float dominant = near[near.size() / 2];
  MaskImage mask(depth.width, depth.height, 0);
  for (int v = v0; v < v1; ++v)
    for (int u = u0; u < u1; ++u) {
      const float d = *depth.at(u, v);
      if (valid(d) && std::abs(d - dominant) <= band) *mask.at(u, v) = 255;
    }
  return mask;
}

void l2_normalise(std::vector<float>& v) {
  double n = 0;
  for (float x : v) n += static_cast<double>(x) * x;
  if (n <= 0) return;
  const float inv = static_cast<float>(1.0 / std::sqrt(n));
  for (float& x : v) x *= inv;
}

std::vector<float> pool_box(const FeatureMap& map, int input_size, int width, int height, const Detection& box) {
  constexpr int kGrid = 7;
  const int C = map.channels;
  // Feature cell (i, j) covers input pixels [stride * j, stride * (j + 1)); its centre is the
  // sample point, so a frame pixel p maps to the cell coordinate p * input / frame / stride - 0.5.
  const float kx = static_cast<float>(input_size) / width / (static_cast<float>(input_size) / map.width);
  const float ky = static_cast<float>(input_size) / height / (static_cast<float>(input_size) / map.height);
  const bool use_mask = !box.mask.empty() && box.mask.width == width && box.mask.height == height;
  std::vector<float> all(C, 0.0f), masked(C, 0.0f);
  int n_masked = 0;
  for (int gy = 0; gy < kGrid; ++gy)
    for (int gx = 0; gx < kGrid; ++gx) {
      const float px = box.x0 + (gx + 0.5f) * (box.x1 - box.x0) / kGrid;
      const float py = box.y0 + (gy + 0.5f) * (box.y1 - box.y0) / kGrid;
      const float fx = std::clamp(px * kx - 0.5f, 0.0f, static_cast<float>(map.width - 1));
      const float fy = std::clamp(py * ky - 0.5f, 0.0f, static_cast<float>(map.height - 1));
      const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
      const int x1 = std::min(x0 + 1, map.width - 1), y1 = std::min(y0 + 1, map.height - 1);
      const float wx = fx - x0, wy = fy - y0;
      const float w[4] = {(1 - wx) * (1 - wy), wx * (1 - wy), (1 - wx) * wy, wx * wy};
      const float* f[4] = {&map.data[(static_cast<size_t>(y0) * map.width + x0) * C],
                           &map.data[(static_cast<size_t>(y0) * map.width + x1) * C],
                           &map.data[(static_cast<size_t>(y1) * map.width + x0) * C],
                           &map.data[(static_cast<size_t>(y1) * map.width + x1) * C]};
      const int mu = std::clamp(static_cast<int>(px), 0, width - 1),
                mv = std::clamp(static_cast<int>(py), 0, height - 1);
      const bool on_mask = use_mask && *box.mask.at(mu, mv) != 0;
      for (int c = 0; c < C; ++c) {
        const float s = w[0] * f[0][c] + w[1] * f[1][c] + w[2] * f[2][c] + w[3] * f[3][c];
        all[c] += s;
        if (on_mask) masked[c] += s;
      }
      n_masked += on_mask;
    }
  std::vector<float>& v = n_masked > 0 ? masked : all;
  l2_normalise(v);
  return v;
}

}  // namespace qnav::centernet
