// The TF.js graph executor on tiny graphs this test writes (JSON + .bin, float16 and float32
// weights) checked against reference loops and hand-computed values, its error messages, the
// CenterNet decoding, masks and pooling on hand-made maps, and (suite CenterNetRealModel,
// labelled slow) the real COCO CenterNet that scripts/models.sh installs, on simulator renders
// of Sweet Home 3D furniture.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "../mesh_util.hpp"
#include "centernet_model.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/sim/furniture_catalog.hpp"
#include "qnav/sim/renderer.hpp"
#include "qnav/stages/detector.hpp"
#include "qnav/stages/encoders.hpp"
#include "tfjs_graph.hpp"

namespace qnav {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using tfjs::Graph;
using tfjs::HostTensor;

// ------------------------------------------------------------------ writing tiny graphs

std::string base64(const std::string& in) {
  static const char* chars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  int val = 0, bits = -6;
  for (unsigned char c : in) {
    val = (val << 8) + c;
    bits += 8;
    while (bits >= 0) {
      out.push_back(chars[(val >> bits) & 0x3F]);
      bits -= 6;
    }
  }
  if (bits > -6) out.push_back(chars[((val << 8) >> (bits + 8)) & 0x3F]);
  while (out.size() % 4) out.push_back('=');
  return out;
}

// Binary16 of a float that binary16 holds exactly (the tests use multiples of 1/64 below 64).
std::uint16_t to_half(float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, 4);
  const std::uint32_t sign = (b >> 16) & 0x8000u;
  const int exp = static_cast<int>((b >> 23) & 0xFF) - 127 + 15;
  if ((b & 0x7FFFFFFFu) == 0) return static_cast<std::uint16_t>(sign);
  return static_cast<std::uint16_t>(sign | (static_cast<std::uint32_t>(exp) << 10) | ((b >> 13) & 0x3FFu));
}

json attr_s(const std::string& s) { return {{"s", base64(s)}}; }
json attr_i(std::int64_t i) { return {{"i", std::to_string(i)}}; }
json attr_b(bool b) { return {{"b", b}}; }
json attr_type(const std::string& t) { return {{"type", t}}; }
json attr_ints(const std::vector<std::int64_t>& v) {
  json list = json::array();
  for (auto x : v) list.push_back(std::to_string(x));
  return {{"list", {{"i", list}}}};
}
json attr_strings(const std::vector<std::string>& v) {
  json list = json::array();
  for (const auto& x : v) list.push_back(base64(x));
  return {{"list", {{"s", list}}}};
}

class TinyGraph {
 public:
  void input(const std::string& name) {
    nodes_.push_back({{"name", name}, {"op", "Placeholder"}, {"attr", {{"dtype", attr_type("DT_FLOAT")}}}});
  }
  // A float weight, stored as float16 (quantized, as tfjs-converter writes it) or float32.
  void weight(const std::string& name, const std::vector<std::int64_t>& shape, const std::vector<float>& v, bool f16) {
    nodes_.push_back({{"name", name}, {"op", "Const"}, {"attr", {{"dtype", attr_type("DT_FLOAT")}}}});
    json w = {{"name", name}, {"shape", shape}, {"dtype", "float32"}};
    if (f16) {
      w["quantization"] = {{"dtype", "float16"}, {"original_dtype", "float32"}};
      for (float x : v) {
        const std::uint16_t h = to_half(x);
        bin_.append(reinterpret_cast<const char*>(&h), 2);
      }
    } else {
      bin_.append(reinterpret_cast<const char*>(v.data()), 4 * v.size());
    }
    manifest_.push_back(w);
  }
  void ints(const std::string& name, const std::vector<std::int64_t>& shape, const std::vector<std::int32_t>& v) {
    nodes_.push_back({{"name", name}, {"op", "Const"}, {"attr", {{"dtype", attr_type("DT_INT32")}}}});
    manifest_.push_back({{"name", name}, {"shape", shape}, {"dtype", "int32"}});
    bin_.append(reinterpret_cast<const char*>(v.data()), 4 * v.size());
  }
  void op(const std::string& name, const std::string& op, const std::vector<std::string>& inputs,
          json attrs = json::object()) {
    nodes_.push_back({{"name", name}, {"op", op}, {"input", inputs}, {"attr", attrs}});
  }
  json document(const std::string& bin_name) const {
    return {{"format", "graph-model"},
            {"modelTopology", {{"node", nodes_}}},
            {"weightsManifest", json::array({{{"paths", {bin_name}}, {"weights", manifest_}}})}};
  }
  // Writes DIR/STEM.json and DIR/STEM.bin; returns the JSON's path.
  fs::path write(const fs::path& dir, const std::string& stem) const {
    fs::create_directories(dir);
    std::ofstream(dir / (stem + ".json")) << document(stem + ".bin").dump(1);
    std::ofstream(dir / (stem + ".bin"), std::ios::binary) << bin_;
    return dir / (stem + ".json");
  }
  std::string& bin() { return bin_; }
  json& nodes() { return nodes_; }

 private:
  json nodes_ = json::array();
  json manifest_ = json::array();
  std::string bin_;
};

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("qnav_centernet_test_" + std::to_string(::getpid())) / name;
  fs::create_directories(dir);
  return dir;
}

// Deterministic test values: multiples of 1/16 in [-2, 2) (exact in binary16).
std::vector<float> values(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<float> v(n);
  for (auto& x : v) x = static_cast<float>(static_cast<int>(rng() % 64) - 32) / 16.0f;
  return v;
}

HostTensor image(int h, int w, int c, unsigned seed) {
  return HostTensor::floats({1, h, w, c}, values(size_t(h) * w * c, seed));
}

// ------------------------------------------------------------------ reference loops

struct Pads {
  int top, bottom, left, right;
};
// TF's SAME: out = ceil(in / stride), total padding split with the extra pixel after.
Pads tf_same(int h, int w, int kh, int kw, int stride, int dil) {
  auto one = [&](int in, int k) {
    const int eff = (k - 1) * dil + 1, out = (in + stride - 1) / stride;
    const int total = std::max((out - 1) * stride + eff - in, 0);
    return std::make_pair(total / 2, total - total / 2);
  };
  const auto [t, b] = one(h, kh);
  const auto [l, r] = one(w, kw);
  return {t, b, l, r};
}

// NHWC convolution. Depthwise: filter [kh, kw, C, M], output channel c * M + m.
HostTensor ref_conv(const HostTensor& x, const std::vector<float>& f, int kh, int kw, int cin, int cout, int stride,
                    int dil, Pads p, bool depthwise, const std::vector<float>& bias = {}) {
  const int H = int(x.shape[1]), W = int(x.shape[2]), C = int(x.shape[3]);
  const int eff_h = (kh - 1) * dil + 1, eff_w = (kw - 1) * dil + 1;
  const int OH = (H + p.top + p.bottom - eff_h) / stride + 1, OW = (W + p.left + p.right - eff_w) / stride + 1;
  const int M = depthwise ? cout / cin : 0;
  HostTensor y = HostTensor::floats({1, OH, OW, cout}, std::vector<float>(size_t(OH) * OW * cout, 0.0f));
  for (int oy = 0; oy < OH; ++oy)
    for (int ox = 0; ox < OW; ++ox)
      for (int o = 0; o < cout; ++o) {
        double s = bias.empty() ? 0.0 : bias[o];
        for (int ky = 0; ky < kh; ++ky)
          for (int kx = 0; kx < kw; ++kx) {
            const int iy = oy * stride + ky * dil - p.top, ix = ox * stride + kx * dil - p.left;
            if (iy < 0 || iy >= H || ix < 0 || ix >= W) continue;
            if (depthwise) {
              const int c = o / M, m = o % M;
              s += x.data[(size_t(iy) * W + ix) * C + c] * f[((size_t(ky) * kw + kx) * cin + c) * M + m];
            } else {
              for (int c = 0; c < cin; ++c)
                s += x.data[(size_t(iy) * W + ix) * C + c] * f[((size_t(ky) * kw + kx) * cin + c) * cout + o];
            }
          }
        y.data[(size_t(oy) * OW + ox) * cout + o] = static_cast<float>(s);
      }
  return y;
}

// tf.image.resize_bilinear, written out from TF's definition of the three modes.
HostTensor ref_resize(const HostTensor& x, int oh, int ow, bool align, bool half) {
  const int H = int(x.shape[1]), W = int(x.shape[2]), C = int(x.shape[3]);
  auto src = [&](int i, int in, int out) {
    const float scale = align && out > 1 ? float(in - 1) / float(out - 1) : float(in) / float(out);
    return half ? (i + 0.5f) * scale - 0.5f : i * scale;
  };
  HostTensor y = HostTensor::floats({1, oh, ow, C}, std::vector<float>(size_t(oh) * ow * C));
  for (int i = 0; i < oh; ++i)
    for (int j = 0; j < ow; ++j) {
      const float sy = src(i, H, oh), sx = src(j, W, ow);
      const int y0 = std::max(int(std::floor(sy)), 0), y1 = std::min(int(std::ceil(sy)), H - 1);
      const int x0 = std::max(int(std::floor(sx)), 0), x1 = std::min(int(std::ceil(sx)), W - 1);
      const float dy = sy - std::floor(sy), dx = sx - std::floor(sx);
      for (int c = 0; c < C; ++c) {
        auto at = [&](int yy, int xx) { return x.data[(size_t(yy) * W + xx) * C + c]; };
        const float top = at(y0, x0) + (at(y0, x1) - at(y0, x0)) * dx;
        const float bot = at(y1, x0) + (at(y1, x1) - at(y1, x0)) * dx;
        y.data[(size_t(i) * ow + j) * C + c] = top + (bot - top) * dy;
      }
    }
  return y;
}

void expect_near(const HostTensor& got, const HostTensor& want, float tol = 1e-4f) {
  ASSERT_EQ(got.shape, want.shape);
  ASSERT_EQ(got.data.size(), want.data.size());
  for (size_t i = 0; i < got.data.size(); ++i) ASSERT_NEAR(got.data[i], want.data[i], tol) << "element " << i;
}

std::vector<float> relu6(std::vector<float> v) {
  for (float& x : v) x = std::clamp(x, 0.0f, 6.0f);
  return v;
}

// ------------------------------------------------------------------ convolutions

TEST(TfjsGraph, Conv2DSameStride2IsAsymmetricAsInTF) {
  // 6x6 input, 3x3 kernel, stride 2: TF pads 0 rows above and 1 below (torch's symmetric 1
  // would shift every output by a pixel).
  TinyGraph g;
  g.input("x");
  const auto f = values(3 * 3 * 2 * 3, 1);
  g.weight("w", {3, 3, 2, 3}, f, true);
  g.op("y", "Conv2D", {"x", "w"},
       {{"strides", attr_ints({1, 2, 2, 1})},
        {"padding", attr_s("SAME")},
        {"data_format", attr_s("NHWC")},
        {"dilations", attr_ints({1, 1, 1, 1})}});
  const Graph graph(g.write(scratch("conv_same"), "m"));
  const HostTensor x = image(6, 6, 2, 2);
  const auto y = graph.run({{"x", x}}, {"y"});
  EXPECT_EQ(y[0].shape, (std::vector<std::int64_t>{1, 3, 3, 3}));
  const Pads p = tf_same(6, 6, 3, 3, 2, 1);
  EXPECT_EQ(p.top, 0);
  EXPECT_EQ(p.bottom, 1);
  expect_near(y[0], ref_conv(x, f, 3, 3, 2, 3, 2, 1, p, false));
}

TEST(TfjsGraph, FusedConv2DBiasReluRelu6ValidAndDilated) {
  TinyGraph g;
  g.input("x");
  const auto f = values(3 * 3 * 3 * 4, 3), b = values(4, 4);
  g.weight("w", {3, 3, 3, 4}, f, true);
  g.weight("b", {4}, b, false);
  g.op("valid_relu", "_FusedConv2D", {"x", "w", "b"},
       {{"strides", attr_ints({1, 1, 1, 1})},
        {"padding", attr_s("VALID")},
        {"fused_ops", attr_strings({"BiasAdd", "Relu"})},
        {"num_args", attr_i(1)},
        {"data_format", attr_s("NHWC")}});
  g.op("same_relu6", "_FusedConv2D", {"x", "w", "b"},
       {{"strides", attr_ints({1, 1, 1, 1})},
        {"padding", attr_s("SAME")},
        {"dilations", attr_ints({1, 2, 2, 1})},
        {"fused_ops", attr_strings({"BiasAdd", "Relu6"})},
        {"num_args", attr_i(1)}});
  const Graph graph(g.write(scratch("fused_conv"), "m"));
  HostTensor x = image(7, 5, 3, 5);
  for (float& v : x.data) v *= 2;  // some outputs above 6, some below 0
  const auto y = graph.run({{"x", x}}, {"valid_relu", "same_relu6"});
  HostTensor want = ref_conv(x, f, 3, 3, 3, 4, 1, 1, {0, 0, 0, 0}, false, b);
  for (float& v : want.data) v = std::max(v, 0.0f);
  expect_near(y[0], want);
  want = ref_conv(x, f, 3, 3, 3, 4, 1, 2, tf_same(7, 5, 3, 3, 1, 2), false, b);
  want.data = relu6(want.data);
  expect_near(y[1], want);
  bool clipped = false;
  for (float v : y[1].data) clipped = clipped || v == 6.0f;
  EXPECT_TRUE(clipped) << "the test input should reach Relu6's upper clip";
}

TEST(TfjsGraph, DepthwiseConvWithMultiplierAndFusedBias) {
  TinyGraph g;
  g.input("x");
  const auto f = values(5 * 5 * 3 * 2, 6), b = values(6, 7);
  g.weight("w", {5, 5, 3, 2}, f, true);
  g.weight("b", {6}, b, true);
  g.op("dw", "DepthwiseConv2dNative", {"x", "w"}, {{"strides", attr_ints({1, 2, 2, 1})}, {"padding", attr_s("SAME")}});
  g.op("fdw", "FusedDepthwiseConv2dNative", {"x", "w", "b"},
       {{"strides", attr_ints({1, 1, 1, 1})},
        {"padding", attr_s("SAME")},
        {"fused_ops", attr_strings({"BiasAdd", "Relu"})},
        {"num_args", attr_i(1)}});
  const Graph graph(g.write(scratch("depthwise"), "m"));
  const HostTensor x = image(8, 6, 3, 8);
  const auto y = graph.run({{"x", x}}, {"dw", "fdw"});
  expect_near(y[0], ref_conv(x, f, 5, 5, 3, 6, 2, 1, tf_same(8, 6, 5, 5, 2, 1), true));
  HostTensor want = ref_conv(x, f, 5, 5, 3, 6, 1, 1, tf_same(8, 6, 5, 5, 1, 1), true, b);
  for (float& v : want.data) v = std::max(v, 0.0f);
  expect_near(y[1], want);
}

TEST(TfjsGraph, MaxPoolSamePadsWithMinusInfinity) {
  TinyGraph g;
  g.input("x");
  g.op("p1", "MaxPool", {"x"},
       {{"ksize", attr_ints({1, 3, 3, 1})}, {"strides", attr_ints({1, 1, 1, 1})}, {"padding", attr_s("SAME")}});
  g.op("p2", "MaxPool", {"x"},
       {{"ksize", attr_ints({1, 3, 3, 1})}, {"strides", attr_ints({1, 2, 2, 1})}, {"padding", attr_s("SAME")}});
  const Graph graph(g.write(scratch("maxpool"), "m"));
  HostTensor x = image(4, 4, 1, 9);
  for (float& v : x.data) v = -std::abs(v) - 1;  // all negative: a zero pad would win
  const auto y = graph.run({{"x", x}}, {"p1", "p2"});
  auto ref = [&](int stride) {
    const Pads p = tf_same(4, 4, 3, 3, stride, 1);
    const int o = (4 + stride - 1) / stride;
    HostTensor r = HostTensor::floats({1, o, o, 1}, std::vector<float>(size_t(o) * o));
    for (int i = 0; i < o; ++i)
      for (int j = 0; j < o; ++j) {
        float m = -INFINITY;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) {
            const int yy = i * stride + a - p.top, xx = j * stride + b - p.left;
            if (yy >= 0 && yy < 4 && xx >= 0 && xx < 4) m = std::max(m, x.data[yy * 4 + xx]);
          }
        r.data[i * o + j] = m;
      }
    return r;
  };
  expect_near(y[0], ref(1));
  expect_near(y[1], ref(2));
}

// ------------------------------------------------------------------ resize

TEST(TfjsGraph, ResizeBilinearLegacyAlignCornersAndHalfPixel) {
  TinyGraph g;
  g.input("x");
  g.ints("size", {2}, {5, 7});
  g.op("legacy", "ResizeBilinear", {"x", "size"},
       {{"align_corners", attr_b(false)}, {"half_pixel_centers", attr_b(false)}});
  g.op("align", "ResizeBilinear", {"x", "size"},
       {{"align_corners", attr_b(true)}, {"half_pixel_centers", attr_b(false)}});
  g.op("half", "ResizeBilinear", {"x", "size"},
       {{"align_corners", attr_b(false)}, {"half_pixel_centers", attr_b(true)}});
  const Graph graph(g.write(scratch("resize"), "m"));
  const HostTensor x = image(3, 4, 2, 10);
  const auto y = graph.run({{"x", x}}, {"legacy", "align", "half"});
  expect_near(y[0], ref_resize(x, 5, 7, false, false));
  expect_near(y[1], ref_resize(x, 5, 7, true, false));
  expect_near(y[2], ref_resize(x, 5, 7, false, true));
}

TEST(TfjsGraph, ResizeBilinearLegacyByHand) {
  // [0, 10] to 4 samples: sources 0, 0.5, 1, 1.5 -> 0, 5, 10, 10 (no half-pixel shift, the
  // last source clamps). A 2x upsampling as the CenterNet head does it.
  TinyGraph g;
  g.input("x");
  g.ints("size", {2}, {1, 4});
  g.op("y", "ResizeBilinear", {"x", "size"}, {{"align_corners", attr_b(false)}, {"half_pixel_centers", attr_b(false)}});
  const Graph graph(g.write(scratch("resize_hand"), "m"));
  const auto y = graph.run({{"x", HostTensor::floats({1, 1, 2, 1}, {0, 10})}}, {"y"});
  EXPECT_EQ(y[0].data, (std::vector<float>{0, 5, 10, 10}));
}

// ------------------------------------------------------------------ the other ops

TEST(TfjsGraph, ElementwiseMeanConcatAndHardSwish) {
  TinyGraph g;
  g.input("x");
  g.weight("three", {}, {3.0f}, true);
  g.weight("sixth", {}, {0.1666259765625f}, true);  // 1/6 as float16, as in CenterNet's hard-swish
  g.weight("row", {3}, {1.0f, -2.0f, 0.5f}, false);
  g.ints("axes", {2}, {1, 2});
  g.ints("axis", {}, {3});
  g.ints("minus_one", {}, {-1});
  g.op("hs_mul", "Mul", {"sixth", "x"});
  g.op("hs_add", "Add", {"x", "three"});
  g.op("hs_relu6", "Relu6", {"hs_add"});
  g.op("hswish", "Mul", {"hs_mul", "hs_relu6"});
  g.op("addv2", "AddV2", {"x", "row"});
  g.op("sub", "Sub", {"x", "row"});
  g.op("relu", "Relu", {"sub"});
  g.op("sig", "Sigmoid", {"x"});
  g.op("id", "Identity", {"sig"});
  g.op("mean", "Mean", {"x", "axes"}, {{"keep_dims", attr_b(true)}});
  g.op("cat", "ConcatV2", {"x", "relu", "axis"}, {{"N", attr_i(2)}});
  g.op("cat_neg", "ConcatV2", {"x", "x", "x", "minus_one"}, {{"N", attr_i(3)}});
  const Graph graph(g.write(scratch("elementwise"), "m"));
  const HostTensor x = image(2, 3, 3, 11);
  const auto y = graph.run({{"x", x}}, {"hswish", "addv2", "sub", "relu", "id", "mean", "cat", "cat_neg"});
  const float row[3] = {1.0f, -2.0f, 0.5f};
  for (size_t i = 0; i < x.data.size(); ++i) {
    const float v = x.data[i], r = row[i % 3];
    EXPECT_NEAR(y[0].data[i], 0.1666259765625f * v * std::clamp(v + 3.0f, 0.0f, 6.0f), 1e-6f);
    EXPECT_FLOAT_EQ(y[1].data[i], v + r);
    EXPECT_FLOAT_EQ(y[2].data[i], v - r);
    EXPECT_FLOAT_EQ(y[3].data[i], std::max(v - r, 0.0f));
    EXPECT_NEAR(y[4].data[i], 1.0f / (1.0f + std::exp(-v)), 1e-6f);
  }
  EXPECT_EQ(y[5].shape, (std::vector<std::int64_t>{1, 1, 1, 3}));
  for (int c = 0; c < 3; ++c) {
    double s = 0;
    for (int i = 0; i < 6; ++i) s += x.data[i * 3 + c];
    EXPECT_NEAR(y[5].data[c], s / 6, 1e-6);
  }
  EXPECT_EQ(y[6].shape, (std::vector<std::int64_t>{1, 2, 3, 6}));
  EXPECT_EQ(y[7].shape, (std::vector<std::int64_t>{1, 2, 3, 9}));
  for (int p = 0; p < 6; ++p)
    for (int c = 0; c < 3; ++c) {
      EXPECT_FLOAT_EQ(y[6].data[p * 6 + c], x.data[p * 3 + c]);
      EXPECT_FLOAT_EQ(y[6].data[p * 6 + 3 + c], std::max(x.data[p * 3 + c] - row[c], 0.0f));
      EXPECT_FLOAT_EQ(y[7].data[p * 9 + 6 + c], x.data[p * 3 + c]);
    }
}

TEST(TfjsGraph, CenterNetStyleDecodingOps) {
  // The ops of CenterNet's own decoding, by hand: a 2x3 heatmap with 2 classes, 3x3 peaks,
  // top-2, cell / class by FloorDiv and FloorMod, box offsets by GatherV2 and StridedSlice.
  TinyGraph g;
  g.input("heat");  // [1, 2, 3, 2]
  g.input("wh");    // [1, 2, 3, 4]
  g.ints("flat", {2}, {1, -1});
  g.ints("k", {}, {2});
  g.ints("classes", {}, {2});
  g.ints("cells_shape", {2}, {6, 4});
  g.ints("vector", {1}, {-1});
  g.ints("boxes_shape", {3}, {1, 2, 4});
  g.ints("gather_axis", {}, {0});
  g.ints("expand_axis", {}, {-1});
  g.ints("b0", {3}, {0, 0, 1});
  g.ints("e0", {3}, {0, 0, 3});
  g.ints("s0", {3}, {1, 1, 1});
  g.ints("neg", {}, {-7});
  g.ints("two", {}, {2});
  g.op("pool", "MaxPool", {"heat"},
       {{"ksize", attr_ints({1, 3, 3, 1})}, {"strides", attr_ints({1, 1, 1, 1})}, {"padding", attr_s("SAME")}});
  g.op("eq", "Equal", {"heat", "pool"});
  g.op("eqf", "Cast", {"eq"}, {{"SrcT", attr_type("DT_BOOL")}, {"DstT", attr_type("DT_FLOAT")}});
  g.op("peaks", "Mul", {"heat", "eqf"});
  g.op("flat_peaks", "Reshape", {"peaks", "flat"});
  g.op("top", "TopKV2", {"flat_peaks", "k"}, {{"sorted", attr_b(true)}});
  g.op("cell", "FloorDiv", {"top:1", "classes"});
  g.op("cls", "FloorMod", {"top:1", "classes"});
  g.op("clsf", "Cast", {"cls"}, {{"SrcT", attr_type("DT_INT32")}, {"DstT", attr_type("DT_FLOAT")}});
  g.op("cells", "Reshape", {"wh", "cells_shape"});
  g.op("cell_flat", "Reshape", {"cell", "vector"});
  g.op("gathered", "GatherV2", {"cells", "cell_flat", "gather_axis"}, {{"batch_dims", attr_i(0)}});
  g.op("boxes", "Reshape", {"gathered", "boxes_shape"});
  g.op("sliced", "StridedSlice", {"boxes", "b0", "e0", "s0"}, {{"begin_mask", attr_i(3)}, {"end_mask", attr_i(3)}});
  g.op("expanded", "ExpandDims", {"clsf", "expand_axis"});
  g.op("neg_div", "FloorDiv", {"neg", "two"});
  g.op("neg_mod", "FloorMod", {"neg", "two"});
  const Graph graph(g.write(scratch("decode_ops"), "m"));
  // Class 0 peaks at cell (0, 0) 0.9; class 1 peaks at cell (1, 2) 0.8 and is 0.7 next to it.
  std::vector<float> heat(12, 0.1f);
  heat[(0 * 3 + 0) * 2 + 0] = 0.9f;
  heat[(1 * 3 + 2) * 2 + 1] = 0.8f;
  heat[(1 * 3 + 1) * 2 + 1] = 0.7f;
  std::vector<float> wh(24);
  for (size_t i = 0; i < wh.size(); ++i) wh[i] = static_cast<float>(i);
  const auto y =
      graph.run({{"heat", HostTensor::floats({1, 2, 3, 2}, heat)}, {"wh", HostTensor::floats({1, 2, 3, 4}, wh)}},
                {"top:0", "top:1", "cell", "cls", "gathered", "sliced", "expanded", "neg_div", "neg_mod", "eq"});
  EXPECT_EQ(y[0].data, (std::vector<float>{0.9f, 0.8f}));
  EXPECT_EQ(y[1].dtype, tfjs::DType::int32);
  EXPECT_EQ(y[1].data, (std::vector<float>{0, 11}));  // flat index (cell * 2 + class)
  EXPECT_EQ(y[2].data, (std::vector<float>{0, 5}));
  EXPECT_EQ(y[3].data, (std::vector<float>{0, 1}));
  EXPECT_EQ(y[4].shape, (std::vector<std::int64_t>{2, 4}));
  EXPECT_EQ(y[4].data, (std::vector<float>{0, 1, 2, 3, 20, 21, 22, 23}));
  EXPECT_EQ(y[5].shape, (std::vector<std::int64_t>{1, 2, 2}));  // [:, :, 1:3], as CenterNet slices its offsets
  EXPECT_EQ(y[5].data, (std::vector<float>{1, 2, 21, 22}));
  EXPECT_EQ(y[6].shape, (std::vector<std::int64_t>{1, 2, 1}));
  EXPECT_EQ(y[6].data, (std::vector<float>{0, 1}));
  EXPECT_EQ(y[7].data, (std::vector<float>{-4}));  // floor(-3.5), not truncation
  EXPECT_EQ(y[8].data, (std::vector<float>{1}));   // sign of the divisor
  EXPECT_EQ(y[9].dtype, tfjs::DType::boolean);
}

TEST(TfjsGraph, StridedSliceMasks) {
  TinyGraph g;
  g.input("x");  // [1, 3, 4]
  g.ints("b", {3}, {0, 1, -3});
  g.ints("e", {3}, {0, 3, 4});
  g.ints("s", {3}, {1, 1, 2});
  g.ints("b2", {2}, {0, 2});
  g.ints("e2", {2}, {1, 3});
  g.ints("s2", {2}, {1, 1});
  g.ints("shape", {3}, {3, -1, 2});
  g.op("a", "StridedSlice", {"x", "b", "e", "s"}, {{"begin_mask", attr_i(1)}, {"end_mask", attr_i(1)}});
  g.op("shrink", "StridedSlice", {"x", "b2", "e2", "s2"}, {{"shrink_axis_mask", attr_i(3)}});
  g.op("reshaped", "Reshape", {"x", "shape"});
  const Graph graph(g.write(scratch("slices"), "m"));
  std::vector<float> v(12);
  for (size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(i);
  const auto y = graph.run({{"x", HostTensor::floats({1, 3, 4}, v)}}, {"a", "shrink", "reshaped"});
  // axis 0 all (mask), rows 1..2, columns 1 and 3 (begin -3 = 1, stride 2).
  EXPECT_EQ(y[0].shape, (std::vector<std::int64_t>{1, 2, 2}));
  EXPECT_EQ(y[0].data, (std::vector<float>{5, 7, 9, 11}));
  EXPECT_EQ(y[1].shape, (std::vector<std::int64_t>{4}));  // x[0, 2, :]
  EXPECT_EQ(y[1].data, (std::vector<float>{8, 9, 10, 11}));
  EXPECT_EQ(y[2].shape, (std::vector<std::int64_t>{3, 2, 2}));
}

// ------------------------------------------------------------------ weights, fetches, constants

TEST(TfjsGraph, WeightsFloat16Float32AndUint8Quantized) {
  TinyGraph g;
  g.input("x");
  g.weight("h", {2, 2}, {1.5f, -0.25f, 0.015625f, 3.0f}, true);
  g.weight("f", {3}, {0.1f, -7.25f, 1e-7f}, false);
  const Graph graph(g.write(scratch("weights"), "m"));
  EXPECT_EQ(graph.constant("h").data, (std::vector<float>{1.5f, -0.25f, 0.015625f, 3.0f}));
  EXPECT_EQ(graph.constant("h").shape, (std::vector<std::int64_t>{2, 2}));
  EXPECT_EQ(graph.constant("f").data, (std::vector<float>{0.1f, -7.25f, 1e-7f}));

  // uint8 affine quantization: value = q * scale + min.
  json doc = g.document("q.bin");
  doc["modelTopology"]["node"].push_back({{"name", "q"}, {"op", "Const"}});
  doc["weightsManifest"][0]["weights"].push_back(
      {{"name", "q"},
       {"shape", {3}},
       {"dtype", "float32"},
       {"quantization", {{"dtype", "uint8"}, {"scale", 0.5}, {"min", -1.0}}}});
  const fs::path dir = scratch("weights_q");
  std::ofstream(dir / "q.json") << doc.dump();
  std::ofstream(dir / "q.bin", std::ios::binary) << g.bin() << std::string("\x00\x02\xff", 3);
  const Graph quantized(dir / "q.json");
  EXPECT_EQ(quantized.constant("q").data, (std::vector<float>{-1.0f, 0.0f, 126.5f}));
}

TEST(TfjsGraph, IntermediateFetchesAndSetConstant) {
  TinyGraph g;
  g.input("x");
  g.ints("size", {2}, {2, 2});
  g.weight("one", {}, {1.0f}, true);
  g.op("plus", "Add", {"x", "one"});
  g.op("up", "ResizeBilinear", {"plus", "size"});
  g.op("out", "Relu", {"up"});
  Graph graph(g.write(scratch("fetch"), "m"));
  EXPECT_EQ(graph.input_names(), (std::vector<std::string>{"x"}));
  const HostTensor x = HostTensor::floats({1, 1, 1, 1}, {2.0f});
  const auto y = graph.run({{"x", x}}, {"plus", "out"});
  EXPECT_EQ(y[0].data, (std::vector<float>{3.0f}));
  EXPECT_EQ(y[1].shape, (std::vector<std::int64_t>{1, 2, 2, 1}));
  graph.set_constant("size", HostTensor::ints({2}, {3, 1}));
  EXPECT_EQ(graph.run({{"x", x}}, {"out"})[0].shape, (std::vector<std::int64_t>{1, 3, 1, 1}));
  EXPECT_THROW(graph.set_constant("plus", x), Error);
  try {
    graph.run({{"x", x}}, {"nowhere"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nowhere"), std::string::npos) << e.what();
  }
  try {
    graph.run({}, {"out"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'x'"), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------------ errors

std::string error_of(const fs::path& file) {
  try {
    Graph g(file);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(TfjsGraphErrors, UnknownOpNamesTheOpTheNodeAndTheFile) {
  TinyGraph g;
  g.input("x");
  g.op("mystery_node", "Erfinv", {"x"});
  const fs::path file = g.write(scratch("unknown_op"), "m");
  const std::string msg = error_of(file);
  EXPECT_NE(msg.find("'Erfinv'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'mystery_node'"), std::string::npos) << msg;
  EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
}

TEST(TfjsGraphErrors, UnsupportedFusedOpAndDataFormatNameTheNode) {
  TinyGraph g;
  g.input("x");
  g.weight("w", {1, 1, 1, 1}, {1.0f}, true);
  g.op("bn_conv", "_FusedConv2D", {"x", "w"},
       {{"fused_ops", attr_strings({"FusedBatchNorm"})}, {"num_args", attr_i(4)}});
  std::string msg = error_of(g.write(scratch("fused_bn"), "m"));
  EXPECT_NE(msg.find("bn_conv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("FusedBatchNorm"), std::string::npos) << msg;
  TinyGraph h;
  h.input("x");
  h.op("nchw_pool", "MaxPool", {"x"}, {{"data_format", attr_s("NCHW")}, {"ksize", attr_ints({1, 1, 2, 2})}});
  msg = error_of(h.write(scratch("nchw"), "m"));
  EXPECT_NE(msg.find("nchw_pool"), std::string::npos) << msg;
  EXPECT_NE(msg.find("NCHW"), std::string::npos) << msg;
}

TEST(TfjsGraphErrors, TruncatedBinNamesTheWeightAndTheFile) {
  TinyGraph g;
  g.input("x");
  g.weight("first", {4}, values(4, 1), false);
  g.weight("second_weight", {8}, values(8, 2), true);
  g.bin().resize(g.bin().size() - 3);
  const fs::path file = g.write(scratch("truncated"), "m");
  const std::string msg = error_of(file);
  EXPECT_NE(msg.find("'second_weight'"), std::string::npos) << msg;
  EXPECT_NE(msg.find((file.parent_path() / "m.bin").string()), std::string::npos) << msg;
}

TEST(TfjsGraphErrors, LongerBinIsNotTheModelsWeightFile) {
  TinyGraph g;
  g.input("x");
  g.weight("w", {2}, {1.0f, 2.0f}, false);
  g.bin() += "extra";
  const fs::path file = g.write(scratch("longer"), "m");
  const std::string msg = error_of(file);
  EXPECT_NE(msg.find("m.bin"), std::string::npos) << msg;
  EXPECT_NE(msg.find("describes 8"), std::string::npos) << msg;
}

TEST(TfjsGraphErrors, MissingFilesAndCorruptJson) {
  const fs::path dir = scratch("missing");
  std::string msg = error_of(dir / "absent.json");
  EXPECT_NE(msg.find((dir / "absent.json").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("no such file"), std::string::npos) << msg;

  TinyGraph g;
  g.input("x");
  g.weight("w", {1}, {1.0f}, false);
  const fs::path file = g.write(dir, "m");
  fs::remove(dir / "m.bin");
  msg = error_of(file);
  EXPECT_NE(msg.find((dir / "m.bin").string()), std::string::npos) << msg;

  std::ofstream(dir / "corrupt.json") << "{\"modelTopology\": {\"node\": [";
  msg = error_of(dir / "corrupt.json");
  EXPECT_NE(msg.find((dir / "corrupt.json").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("corrupt JSON"), std::string::npos) << msg;
}

// ------------------------------------------------------------------ decoding, masks, pooling

centernet::FrameOutputs frame_with_peaks() {
  centernet::FrameOutputs f;
  f.image_width = f.image_height = 256;
  f.input_size = 320;  // heatmap 80x80 (stride 4 in input pixels)
  f.heatmap = {80, 80, 80, std::vector<float>(80 * 80 * 80, 0.01f)};
  f.sizes = {80, 80, 4, std::vector<float>(80 * 80 * 4, 8.0f)};
  auto peak = [&](int y, int x, int c, float s, float l, float t, float r, float b) {
    f.heatmap.data[(size_t(y) * 80 + x) * 80 + c] = s;
    float* d = &f.sizes.data[(size_t(y) * 80 + x) * 4];
    d[0] = l, d[1] = t, d[2] = r, d[3] = b;
  };
  peak(40, 20, 57, 0.8f, 40, 20, 60, 40);  // couch centred at input (80, 160)
  peak(40, 21, 57, 0.7f, 40, 20, 60, 40);  // its neighbour: not a 3x3 peak
  peak(41, 25, 57, 0.6f, 40, 20, 60, 40);  // same class, overlapping: NMS drops it
  peak(40, 22, 56, 0.5f, 40, 20, 60, 40);  // a chair overlapping the couch: another class, kept
  peak(10, 70, 58, 0.2f, 4, 4, 4, 4);      // below the threshold
  return f;
}

TEST(CenterNetDecode, PeaksBoxesInFramePixelsAndClassWiseNms) {
  centernet::DecodeOptions o;
  o.score_threshold = 0.3;
  o.nms_iou = 0.5;
  const auto boxes = centernet::decode(frame_with_peaks(), o);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[0].class_id, 57);
  EXPECT_EQ(centernet::coco_labels()[boxes[0].class_id], "couch");
  EXPECT_FLOAT_EQ(boxes[0].score, 0.8f);
  // Input pixels (80 - 40, 160 - 20, 80 + 60, 160 + 40) scaled by 256 / 320.
  EXPECT_FLOAT_EQ(boxes[0].x0, 32.0f);
  EXPECT_FLOAT_EQ(boxes[0].y0, 112.0f);
  EXPECT_FLOAT_EQ(boxes[0].x1, 112.0f);
  EXPECT_FLOAT_EQ(boxes[0].y1, 160.0f);
  EXPECT_EQ(boxes[1].class_id, 56);
  o.max_detections = 1;
  EXPECT_EQ(centernet::decode(frame_with_peaks(), o).size(), 1u);
  o.nms_iou = 0.95;
  o.max_detections = 20;
  EXPECT_EQ(centernet::decode(frame_with_peaks(), o).size(), 3u);
  EXPECT_EQ(centernet::coco_labels().size(), 80u);
  EXPECT_EQ(centernet::coco_labels()[0], "person");
  EXPECT_EQ(centernet::coco_labels()[58], "potted plant");
  EXPECT_EQ(centernet::coco_labels()[79], "toothbrush");
}

TEST(CenterNetDecode, DepthMaskKeepsTheDominantDepth) {
  DepthImage depth(64, 64, 3.0f);  // a wall at 3 m
  for (int v = 20; v < 50; ++v)
    for (int u = 10; u < 40; ++u) *depth.at(u, v) = 1.2f + 0.002f * u;  // the object, slightly slanted
  *depth.at(30, 30) = std::nanf("");
  Detection d;
  d.x0 = 5, d.y0 = 15, d.x1 = 45, d.y1 = 55;  // the box also catches wall around the object
  const MaskImage m = centernet::depth_mask(d, depth, 0.25);
  ASSERT_EQ(m.width, 64);
  int on = 0, wrong = 0;
  for (int v = 0; v < 64; ++v)
    for (int u = 0; u < 64; ++u) {
      const bool object = u >= 10 && u < 40 && v >= 20 && v < 50 && !(u == 30 && v == 30);
      on += *m.at(u, v) != 0;
      wrong += (*m.at(u, v) != 0) != object;
    }
  EXPECT_EQ(on, 30 * 30 - 1);
  EXPECT_EQ(wrong, 0);
  DepthImage empty(64, 64, std::nanf(""));
  EXPECT_TRUE(centernet::depth_mask(d, empty, 0.25).empty());
}

TEST(CenterNetDecode, PoolBoxAveragesInsideTheBoxOrItsMask) {
  // A 4x4 trunk (stride 32 at input 128 on a 128x128 frame): channel 0 is 1 in the left half,
  // channel 1 is 1 in the right half.
  centernet::FeatureMap map{4, 4, 2, std::vector<float>(32, 0.0f)};
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) map.data[(y * 4 + x) * 2 + (x < 2 ? 0 : 1)] = 1.0f;
  Detection left;
  left.x0 = 0, left.y0 = 0, left.x1 = 48, left.y1 = 128;  // cell centres 16 and 48: samples reach 0.5 only at the edge
  auto v = centernet::pool_box(map, 128, 128, 128, left);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_NEAR(v[0] * v[0] + v[1] * v[1], 1.0, 1e-5);
  EXPECT_GT(v[0], 0.99f);
  Detection whole;
  whole.x0 = 0, whole.y0 = 0, whole.x1 = 128, whole.y1 = 128;
  v = centernet::pool_box(map, 128, 128, 128, whole);
  EXPECT_NEAR(v[0], v[1], 1e-5);
  whole.mask = MaskImage(128, 128, 0);
  for (int y = 0; y < 128; ++y)
    for (int x = 96; x < 128; ++x) *whole.mask.at(x, y) = 1;  // the mask: the right quarter
  v = centernet::pool_box(map, 128, 128, 128, whole);
  EXPECT_GT(v[1], 0.99f);
}

// ------------------------------------------------------------------ the real model (slow)

// A 8 x 8 m room (floor, four walls, ceiling) with furniture from the Debian catalogs, lit
// from above. `floor_rgb` lets two rooms look different.
struct Room {
  std::shared_ptr<sim::TriMesh> mesh = std::make_shared<sim::TriMesh>();
  std::vector<std::pair<int, std::string>> objects;  // instance id, catalog name
};

const sim::FurnitureCatalog& catalog() {
  static const sim::FurnitureCatalog c = sim::FurnitureCatalog::load(sim::FurnitureCatalog::default_files());
  return c;
}

Room make_room(const Eigen::Vector3f& floor_rgb, const Eigen::Vector3f& wall_rgb) {
  Room r;
  sim::Material floor, wall;
  floor.name = "floor";
  floor.diffuse = floor_rgb;
  wall.name = "wall";
  wall.diffuse = wall_rgb;
  r.mesh->materials = {floor, wall};
  qnav::test::add_box(*r.mesh, {-1, -4, -0.05f}, {7, 4, 0}, -1, 0);
  qnav::test::add_box(*r.mesh, {6, -4, 0}, {6.1f, 4, 2.7f}, -1, 1);
  qnav::test::add_box(*r.mesh, {-1.1f, -4, 0}, {-1, 4, 2.7f}, -1, 1);
  qnav::test::add_box(*r.mesh, {-1, 3.9f, 0}, {7, 4, 2.7f}, -1, 1);
  qnav::test::add_box(*r.mesh, {-1, -4, 0}, {7, -3.9f, 2.7f}, -1, 1);
  qnav::test::add_box(*r.mesh, {-1, -4, 2.7f}, {7, 4, 2.8f}, -1, 1);
  return r;
}

// Places catalog entry `id` with its front towards -x (facing a camera at smaller x), its
// front edge at x = `front_x`, centred on y.
void place(Room& room, const std::string& id, float front_x, float y, int instance) {
  const sim::CatalogEntry* entry = nullptr;
  for (const auto& e : catalog().entries())
    if (e.id == id) entry = &e;
  ASSERT_NE(entry, nullptr) << id << " is not in the Debian furniture catalogs";
  const auto model = catalog().load_model(*entry);
  const Eigen::Affine3f pose = Eigen::Translation3f(front_x + static_cast<float>(entry->depth) / 2, y, 0) *
                               Eigen::AngleAxisf(static_cast<float>(-M_PI / 2), Eigen::Vector3f::UnitZ());
  room.mesh->append(*model, pose, instance);
  room.objects.emplace_back(instance, entry->name);
}

struct View {
  ImageRGB rgb;
  DepthImage depth;
  InstanceImage ids;
};

View render(const Room& room, double x, double y, double yaw) {
  const sim::Renderer renderer(room.mesh, {Eigen::Vector3f(2.5f, 0, 2.4f)});
  View v;
  renderer.render(Pose::from_position_yaw({x, y, 1.0}, yaw), CameraModel::from_fov(256, 256, 90, 90), &v.rgb, &v.depth,
                  &v.ids);
  return v;
}

// The projected box of instance `id` in a view (its pixels' extent).
Detection projected_box(const View& v, int id) {
  Detection d;
  d.x0 = d.y0 = 1e9f;
  d.x1 = d.y1 = -1e9f;
  for (int r = 0; r < v.ids.height; ++r)
    for (int c = 0; c < v.ids.width; ++c)
      if (*v.ids.at(c, r) == id) {
        d.x0 = std::min(d.x0, float(c));
        d.y0 = std::min(d.y0, float(r));
        d.x1 = std::max(d.x1, float(c + 1));
        d.y1 = std::max(d.y1, float(r + 1));
      }
  return d;
}

float box_iou(const Detection& a, const Detection& b) {
  const float w = std::max(0.0f, std::min(a.x1, b.x1) - std::max(a.x0, b.x0));
  const float h = std::max(0.0f, std::min(a.y1, b.y1) - std::max(a.y0, b.y0));
  return w * h / (a.area() + b.area() - w * h);
}

float cosine(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += double(a[i]) * b[i];
  return static_cast<float>(s);  // both are L2-normalised
}

class CenterNetRealModel : public ::testing::Test {
 protected:
  void SetUp() override {
    try {
      model_path_ = centernet::default_model_path();
    } catch (const Error& e) {
      FAIL() << e.what();
    }
    ASSERT_FALSE(sim::FurnitureCatalog::default_files().empty())
        << "sweethome3d-furniture is not installed (scripts/setup.sh)";
  }
  template <class StageT>
  std::unique_ptr<StageT> make(const std::string& type, const std::string& key) {
    StageConfig sc = StageConfig::of_type(type);
    sc.key_path = "pipeline." + key;
    return registry_.create<StageT>(sc, settings_);
  }
  fs::path model_path_;
  const Settings settings_;
  PluginRegistry registry_{std::vector<fs::path>{fs::path(QNAV_BUILD_PLUGIN_DIR)}};
};

// The living room: a three-seat sofa ahead, an armchair to its left and a plant to its right.
Room living_room() {
  Room r = make_room({0.55f, 0.45f, 0.35f}, {0.85f, 0.85f, 0.8f});
  place(r, "Scopia#beige_sofa", 3.0f, 0.0f, 1);
  place(r, "Scopia#armchair", 3.0f, 2.0f, 2);
  place(r, "Blend Swap CC-0#plant", 3.0f, -2.0f, 3);
  return r;
}

TEST_F(CenterNetRealModel, DetectsCouchChairAndPottedPlantWithDepthMasks) {
  auto detector = make<Detector>("centernet", "detector");
  const Room room = living_room();
  struct Shot {
    double y, yaw;
    int instance;
    std::vector<std::string> labels;
  };
  const std::vector<Shot> shots = {
      {0.2, 0.05, 1, {"couch"}}, {1.8, 0.0, 2, {"chair", "couch"}}, {-1.8, 0.0, 3, {"potted plant", "vase"}}};
  for (const Shot& s : shots) {
    const View v = render(room, 1.5, s.y, s.yaw);
    const Detection truth = projected_box(v, s.instance);
    DetectorInput in;
    in.rgb = &v.rgb;
    in.depth = &v.depth;
    const auto dets = detector->detect(in);
    const Detection* best = nullptr;
    std::string seen;
    for (const auto& d : dets) {
      seen += " " + d.label + " " + std::to_string(d.score).substr(0, 4) + " iou " +
              std::to_string(box_iou(d, truth)).substr(0, 4) + ";";
      if (std::find(s.labels.begin(), s.labels.end(), d.label) != s.labels.end() && box_iou(d, truth) > 0.5 &&
          (!best || d.score > best->score))
        best = &d;
    }
    std::printf("instance %d (%s): %s\n", s.instance, room.objects[s.instance - 1].second.c_str(), seen.c_str());
    ASSERT_NE(best, nullptr) << "no " << s.labels[0] << " over instance " << s.instance << "; saw" << seen;
    EXPECT_EQ(best->label_id, std::find(centernet::coco_labels().begin(), centernet::coco_labels().end(), best->label) -
                                  centernet::coco_labels().begin());
    EXPECT_GE(best->score, 0.3f);
    // The depth mask covers the object's pixels in the box and little else.
    ASSERT_EQ(best->mask.width, 256);
    int on = 0, on_object = 0, object = 0;
    for (int r = int(best->y0); r < int(std::ceil(best->y1)); ++r)
      for (int c = int(best->x0); c < int(std::ceil(best->x1)); ++c) {
        const bool is_object = *v.ids.at(c, r) == s.instance;
        object += is_object;
        on += *best->mask.at(c, r) != 0;
        on_object += *best->mask.at(c, r) != 0 && is_object;
      }
    std::printf("  mask: recall %.2f, precision %.2f\n", double(on_object) / object, double(on_object) / on);
    // Foliage spreads over more depth than the band, so recall is the looser bound.
    EXPECT_GT(on_object, 0.5 * object) << "mask recall";
    EXPECT_GT(on_object, 0.7 * on) << "mask precision";
  }
  // The goal image has no depth: the box only (an empty mask).
  const View v = render(room, 1.5, 0.2, 0.05);
  DetectorInput goal;
  goal.rgb = &v.rgb;
  goal.goal_image = true;
  const auto dets = detector->detect(goal);
  ASSERT_FALSE(dets.empty());
  for (const auto& d : dets) EXPECT_TRUE(d.mask.empty());
}

TEST_F(CenterNetRealModel, TrunkEmbeddingsOfNearbyViewsAreCloserThanOfAnotherRoom) {
  auto encoder = make<ObservationEncoder>("centernet_trunk", "observation_encoder");
  const Room living = living_room();
  Room other = make_room({0.3f, 0.3f, 0.35f}, {0.6f, 0.75f, 0.9f});
  place(other, "Blend Swap CC-BY#mediumIndoorPlant", 2.0f, 0.0f, 1);
  place(other, "Scopia#chair", 3.5f, 1.5f, 2);
  const auto a = encoder->encode(render(living, 1.5, 0.2, 0.05).rgb);
  const auto b = encoder->encode(render(living, 1.3, 0.0, -0.05).rgb);
  const auto c = encoder->encode(render(other, 1.0, 0.0, 0.1).rgb);
  ASSERT_EQ(a.size(), 480u);
  EXPECT_NEAR(cosine(a, a), 1.0f, 1e-5f);
  std::printf("trunk cosine: nearby views %.3f, other room %.3f / %.3f\n", cosine(a, b), cosine(a, c), cosine(b, c));
  EXPECT_GT(cosine(a, b), cosine(a, c));
  EXPECT_GT(cosine(a, b), cosine(b, c));
}

TEST_F(CenterNetRealModel, RoiFeaturesMatchTheSameObjectAcrossViewsAndShareOneInference) {
  auto detector = make<Detector>("centernet", "detector");
  auto trunk = make<ObservationEncoder>("centernet_trunk", "observation_encoder");
  auto roi = make<ObjectEncoder>("centernet_roi", "object_encoder");
  const Room room = living_room();
  // Two views of the sofa (1.5 m and 1.9 m away, slightly turned) and one that has the plant.
  const View v1 = render(room, 1.5, 0.2, 0.05), v2 = render(room, 1.1, -0.2, -0.1);
  const View v3 = render(room, 1.5, -1.8, 0.0);
  std::vector<Detection> sofa1 = {projected_box(v1, 1)}, sofa2 = {projected_box(v2, 1)}, plant = {projected_box(v3, 3)};
  // The three stages on one frame run the network once (the model's frame cache).
  const auto model = centernet::CenterNetModel::shared(model_path_, 320);
  const int before = model->inferences();
  DetectorInput in;
  in.rgb = &v1.rgb;
  in.depth = &v1.depth;
  const auto dets = detector->detect(in);
  trunk->encode(v1.rgb);
  const auto f1 = roi->encode(v1.rgb, sofa1);
  EXPECT_EQ(model->inferences(), before + 1);
  const auto f2 = roi->encode(v2.rgb, sofa2);
  const auto f3 = roi->encode(v3.rgb, plant);
  ASSERT_EQ(f1.size(), 1u);
  ASSERT_EQ(f1[0].size(), 480u);
  std::printf("roi cosine: same sofa %.3f, sofa vs plant %.3f\n", cosine(f1[0], f2[0]), cosine(f1[0], f3[0]));
  EXPECT_GT(cosine(f1[0], f2[0]), cosine(f1[0], f3[0]));
  EXPECT_GT(cosine(f1[0], f2[0]), cosine(f2[0], f3[0]));
  // Detections straight from the detector work too, one vector each, masks used.
  const auto fd = roi->encode(v1.rgb, dets);
  ASSERT_EQ(fd.size(), dets.size());
  EXPECT_TRUE(roi->encode(v1.rgb, {}).empty());
}

TEST_F(CenterNetRealModel, InputSizeMustBeAMultipleOf32AndModelPathIsChecked) {
  StageConfig sc = StageConfig::of_type("centernet");
  sc.key_path = "pipeline.detector";
  sc.node["input_size"] = 300;
  try {
    registry_.create<Detector>(sc, settings_);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pipeline.detector.input_size"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("300"), std::string::npos) << e.what();
  }
  sc.node["input_size"] = 256;
  sc.node["model"] = "/nonexistent/centernet.json";
  try {
    registry_.create<Detector>(sc, settings_);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pipeline.detector.model"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/nonexistent/centernet.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace qnav
