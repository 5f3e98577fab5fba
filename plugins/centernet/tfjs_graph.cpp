// TF.js graph models executed with LibTorch (ATen). The only translation unit of the
// CenterNet library that includes torch headers: ATen alone is enough (no autograd, no
// modules), which keeps its compile time well under <torch/torch.h>'s.
//
// Layout: every tensor keeps TF's logical shape (NHWC for images), so broadcasting, Mean,
// ConcatV2, Reshape and StridedSlice follow TF directly. Convolutions and pooling permute to
// NCHW views for ATen and back; ATen's oneDNN kernels take channels-last views without copies.
#include "tfjs_graph.hpp"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <c10/core/InferenceMode.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unordered_map>

#include "qnav/error.hpp"

namespace qnav::tfjs {

namespace fs = std::filesystem;
using json = nlohmann::json;

// ---------------------------------------------------------------- HostTensor

std::int64_t HostTensor::size() const {
  std::int64_t n = 1;
  for (auto d : shape) n *= d;
  return n;
}

HostTensor HostTensor::floats(std::vector<std::int64_t> shape, std::vector<float> data) {
  HostTensor t;
  t.shape = std::move(shape);
  t.dtype = DType::float32;
  t.data = std::move(data);
  return t;
}

HostTensor HostTensor::ints(std::vector<std::int64_t> shape, const std::vector<std::int32_t>& data) {
  HostTensor t;
  t.shape = std::move(shape);
  t.dtype = DType::int32;
  t.data.assign(data.begin(), data.end());
  return t;
}

namespace {

at::ScalarType scalar_type(DType d) {
  switch (d) {
    case DType::float32:
      return at::kFloat;
    case DType::int32:
      return at::kInt;
    case DType::boolean:
      return at::kBool;
  }
  return at::kFloat;
}

at::Tensor to_aten(const HostTensor& h) {
  if (static_cast<std::int64_t>(h.data.size()) != h.size())
    throw Error("tensor of shape with " + std::to_string(h.size()) + " elements holds " +
                std::to_string(h.data.size()) + " values");
  at::Tensor f = at::from_blob(const_cast<float*>(h.data.data()), h.shape, at::kFloat).clone();
  return h.dtype == DType::float32 ? f : f.to(scalar_type(h.dtype));
}

HostTensor to_host(const at::Tensor& t) {
  HostTensor h;
  h.shape.assign(t.sizes().begin(), t.sizes().end());
  h.dtype = t.scalar_type() == at::kFloat  ? DType::float32
            : t.scalar_type() == at::kBool ? DType::boolean
                                           : DType::int32;
  const at::Tensor f = t.to(at::kFloat).contiguous();
  h.data.assign(f.data_ptr<float>(), f.data_ptr<float>() + f.numel());
  return h;
}

// ---------------------------------------------------------------- JSON attrs

std::string base64_decode(const std::string& in) {
  static const std::string chars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  int val = 0, bits = -8;
  for (char c : in) {
    const auto p = chars.find(c);
    if (p == std::string::npos) break;  // '=' padding ends the data
    val = (val << 6) + static_cast<int>(p);
    bits += 6;
    if (bits >= 0) {
      out.push_back(static_cast<char>((val >> bits) & 0xFF));
      bits -= 8;
    }
  }
  return out;
}

// IEEE 754 binary16 to binary32, subnormals, infinities and NaN included.
float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = (h & 0x8000u) << 16;
  std::uint32_t exp = (h >> 10) & 0x1Fu;
  std::uint32_t mant = h & 0x3FFu;
  std::uint32_t bits;
  if (exp == 0) {
    if (mant == 0) {
      bits = sign;
    } else {  // subnormal: normalise
      exp = 127 - 15 + 1;
      while (!(mant & 0x400u)) {
        mant <<= 1;
        --exp;
      }
      mant &= 0x3FFu;
      bits = sign | (exp << 23) | (mant << 13);
    }
  } else if (exp == 0x1F) {
    bits = sign | 0x7F800000u | (mant << 13);
  } else {
    bits = sign | ((exp + 127 - 15) << 23) | (mant << 13);
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

DType dtype_from_tf(const std::string& t, const std::string& where) {
  if (t == "DT_FLOAT") return DType::float32;
  if (t == "DT_INT32") return DType::int32;
  if (t == "DT_BOOL") return DType::boolean;
  throw Error(where + ": dtype " + t + " is not supported (float32, int32, bool)");
}

// ---------------------------------------------------------------- nodes

struct Input {
  int node = -1;
  int output = 0;
};

enum class Padding { same, valid, explicit_ };

// Window parameters of a convolution or pooling node, parsed once at load.
struct Window {
  int stride_h = 1, stride_w = 1, dil_h = 1, dil_w = 1, k_h = 1, k_w = 1;
  Padding padding = Padding::valid;
  std::int64_t explicit_pads[4] = {0, 0, 0, 0};  // top, bottom, left, right
  bool relu = false, relu6 = false, bias = false;
};

struct Node;
using OpFn = std::vector<at::Tensor> (*)(const Node&, const std::vector<at::Tensor>&);

struct Node {
  std::string name, op;
  json attr;
  std::vector<Input> inputs;
  std::vector<std::string> input_names;
  OpFn fn = nullptr;
  Window window;
  at::Tensor weight;  // convolutions with a Const filter: the filter in ATen's layout
  int groups = 1;     // depthwise: input channels
  at::Tensor value;   // Const nodes

  [[noreturn]] void fail(const std::string& what) const { throw Error("node '" + name + "' (op " + op + "): " + what); }
  const json* find_attr(const std::string& key) const {
    auto it = attr.find(key);
    return it == attr.end() ? nullptr : &*it;
  }
  bool attr_bool(const std::string& key, bool dflt) const {
    const json* a = find_attr(key);
    return a && a->contains("b") ? (*a)["b"].get<bool>() : dflt;
  }
  std::int64_t attr_int(const std::string& key, std::int64_t dflt) const {
    const json* a = find_attr(key);
    if (!a || !a->contains("i")) return dflt;
    const json& v = (*a)["i"];
    return v.is_string() ? std::stoll(v.get<std::string>()) : v.get<std::int64_t>();
  }
  float attr_float(const std::string& key, float dflt) const {
    const json* a = find_attr(key);
    return a && a->contains("f") ? (*a)["f"].get<float>() : dflt;
  }
  std::string attr_string(const std::string& key, const std::string& dflt) const {
    const json* a = find_attr(key);
    return a && a->contains("s") ? base64_decode((*a)["s"].get<std::string>()) : dflt;
  }
  std::string attr_type(const std::string& key, const std::string& dflt) const {
    const json* a = find_attr(key);
    return a && a->contains("type") ? (*a)["type"].get<std::string>() : dflt;
  }
  std::vector<std::int64_t> attr_ints(const std::string& key) const {
    std::vector<std::int64_t> out;
    const json* a = find_attr(key);
    if (!a || !a->contains("list") || !(*a)["list"].contains("i")) return out;
    for (const auto& v : (*a)["list"]["i"])
      out.push_back(v.is_string() ? std::stoll(v.get<std::string>()) : v.get<std::int64_t>());
    return out;
  }
  std::vector<std::string> attr_strings(const std::string& key) const {
    std::vector<std::string> out;
    const json* a = find_attr(key);
    if (!a || !a->contains("list") || !(*a)["list"].contains("s")) return out;
    for (const auto& v : (*a)["list"]["s"]) out.push_back(base64_decode(v.get<std::string>()));
    return out;
  }
};

std::vector<std::int64_t> int_values(const Node& n, const at::Tensor& t, const char* what) {
  if (t.scalar_type() != at::kInt && t.scalar_type() != at::kLong)
    n.fail(std::string(what) + " must be an int32 tensor");
  const at::Tensor l = t.to(at::kLong).contiguous().reshape({-1});
  return std::vector<std::int64_t>(l.data_ptr<std::int64_t>(), l.data_ptr<std::int64_t>() + l.numel());
}

std::int64_t int_scalar(const Node& n, const at::Tensor& t, const char* what) {
  const auto v = int_values(n, t, what);
  if (v.size() != 1) n.fail(std::string(what) + " must hold one value");
  return v[0];
}

void need_inputs(const Node& n, const std::vector<at::Tensor>& in, size_t count) {
  if (in.size() < count) n.fail("needs " + std::to_string(count) + " inputs, has " + std::to_string(in.size()));
}

// TF's padding of one spatial dimension: SAME puts the odd pixel after (bottom / right).
std::pair<std::int64_t, std::int64_t> same_pads(std::int64_t in, int k, int stride, int dil) {
  const std::int64_t eff = static_cast<std::int64_t>(k - 1) * dil + 1;
  const std::int64_t out = (in + stride - 1) / stride;
  const std::int64_t total = std::max<std::int64_t>((out - 1) * stride + eff - in, 0);
  return {total / 2, total - total / 2};
}

void window_pads(const Node& n, const at::Tensor& x_nhwc, int k_h, int k_w, std::int64_t pads[4]) {
  const Window& w = n.window;
  if (w.padding == Padding::valid) {
    std::fill(pads, pads + 4, 0);
  } else if (w.padding == Padding::explicit_) {
    std::copy(w.explicit_pads, w.explicit_pads + 4, pads);
  } else {
    std::tie(pads[0], pads[1]) = same_pads(x_nhwc.size(1), k_h, w.stride_h, w.dil_h);
    std::tie(pads[2], pads[3]) = same_pads(x_nhwc.size(2), k_w, w.stride_w, w.dil_w);
  }
}

at::Tensor nchw(const at::Tensor& x) { return x.permute({0, 3, 1, 2}); }
at::Tensor nhwc(const at::Tensor& x) { return x.permute({0, 2, 3, 1}); }

void need_image(const Node& n, const at::Tensor& x) {
  if (x.dim() != 4) n.fail("input must be a 4-D NHWC tensor, got " + std::to_string(x.dim()) + "-D");
  if (x.scalar_type() != at::kFloat) n.fail("input must be float32");
}

// Conv2D, _FusedConv2D (BiasAdd + Relu / Relu6), DepthwiseConv2dNative and its fused form.
at::Tensor convolution(const Node& n, const std::vector<at::Tensor>& in) {
  need_image(n, in[0]);
  at::Tensor w = n.weight;
  int groups = n.groups;
  const bool depthwise = n.op.find("Depthwise") != std::string::npos;
  if (!w.defined()) {  // filter computed by the graph: convert on every run
    const at::Tensor f = in[1];
    if (depthwise) {
      groups = static_cast<int>(f.size(2));
      w = f.reshape({f.size(0), f.size(1), f.size(2) * f.size(3)}).permute({2, 0, 1}).unsqueeze(1).contiguous();
    } else {
      w = f.permute({3, 2, 0, 1}).contiguous();
    }
  }
  if (in[0].size(3) != w.size(1) * groups)
    n.fail("input has " + std::to_string(in[0].size(3)) + " channels, the filter expects " +
           std::to_string(w.size(1) * groups));
  at::Tensor bias;
  if (n.window.bias) {
    need_inputs(n, in, 3);
    bias = in[2];
  }
  std::int64_t p[4];
  window_pads(n, in[0], static_cast<int>(w.size(2)), static_cast<int>(w.size(3)), p);
  at::Tensor x = nchw(in[0]);
  const std::vector<std::int64_t> stride = {n.window.stride_h, n.window.stride_w};
  const std::vector<std::int64_t> dil = {n.window.dil_h, n.window.dil_w};
  at::Tensor y;
  if (p[0] == p[1] && p[2] == p[3]) {
    const std::vector<std::int64_t> pad = {p[0], p[2]};
    y = at::conv2d(x, w, bias, stride, pad, dil, groups);
  } else {  // TF's asymmetric SAME padding (stride 2, even input): pad explicitly
    x = at::constant_pad_nd(x, {p[2], p[3], p[0], p[1]}, 0);
    const std::vector<std::int64_t> none = {0, 0};
    y = at::conv2d(x, w, bias, stride, none, dil, groups);
  }
  if (n.window.relu) y = at::relu(y);
  if (n.window.relu6) y = at::clamp(y, 0, 6);
  return nhwc(y);
}

std::vector<at::Tensor> op_conv(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 2);
  return {convolution(n, in)};
}

std::vector<at::Tensor> op_maxpool(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 1);
  need_image(n, in[0]);
  std::int64_t p[4];
  window_pads(n, in[0], n.window.k_h, n.window.k_w, p);
  at::Tensor x = nchw(in[0]);
  // TF pads windows with -inf (padding never wins the max).
  if (p[0] || p[1] || p[2] || p[3])
    x = at::constant_pad_nd(x, {p[2], p[3], p[0], p[1]}, -std::numeric_limits<float>::infinity());
  const at::Tensor y = at::max_pool2d(x, {n.window.k_h, n.window.k_w}, {n.window.stride_h, n.window.stride_w});
  return {nhwc(y)};
}

// One axis of TF's ResizeBilinear: source positions, both neighbours and the weight.
void resize_axis(std::int64_t in, std::int64_t out, bool align_corners, bool half_pixel, at::Tensor& lo, at::Tensor& hi,
                 at::Tensor& frac) {
  const float scale = (align_corners && out > 1) ? static_cast<float>(in - 1) / static_cast<float>(out - 1)
                                                 : static_cast<float>(in) / static_cast<float>(out);
  std::vector<std::int64_t> l(out), h(out);
  std::vector<float> f(out);
  for (std::int64_t i = 0; i < out; ++i) {
    const float src = half_pixel ? (static_cast<float>(i) + 0.5f) * scale - 0.5f : static_cast<float>(i) * scale;
    const float fl = std::floor(src);
    l[i] = std::max<std::int64_t>(static_cast<std::int64_t>(fl), 0);
    h[i] = std::min<std::int64_t>(static_cast<std::int64_t>(std::ceil(src)), in - 1);
    f[i] = src - fl;
  }
  lo = at::tensor(l, at::kLong);
  hi = at::tensor(h, at::kLong);
  frac = at::tensor(f, at::kFloat);
}

std::vector<at::Tensor> op_resize_bilinear(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 2);
  need_image(n, in[0]);
  const auto size = int_values(n, in[1], "size");
  if (size.size() != 2 || size[0] <= 0 || size[1] <= 0) n.fail("size must be two positive values");
  const bool ac = n.attr_bool("align_corners", false), hp = n.attr_bool("half_pixel_centers", false);
  at::Tensor lo, hi, fr;
  resize_axis(in[0].size(1), size[0], ac, hp, lo, hi, fr);
  const at::Tensor top = in[0].index_select(1, lo), bottom = in[0].index_select(1, hi);
  const at::Tensor rows = top + (bottom - top) * fr.view({1, -1, 1, 1});
  resize_axis(in[0].size(2), size[1], ac, hp, lo, hi, fr);
  const at::Tensor left = rows.index_select(2, lo), right = rows.index_select(2, hi);
  return {left + (right - left) * fr.view({1, 1, -1, 1})};
}

std::vector<at::Tensor> op_identity(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 1);
  return {in[0]};
}
std::vector<at::Tensor> op_add(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 2);
  return {in[0] + in[1]};
}
std::vector<at::Tensor> op_sub(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 2);
  return {in[0] - in[1]};
}
std::vector<at::Tensor> op_mul(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 2);
  return {in[0] * in[1]};
}
std::vector<at::Tensor> op_floordiv(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 2);
  return {at::div(in[0], in[1], "floor")};
}
std::vector<at::Tensor> op_floormod(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 2);
  return {at::remainder(in[0], in[1])};  // sign of the divisor, as TF's FloorMod
}
std::vector<at::Tensor> op_equal(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 2);
  return {at::eq(in[0], in[1])};
}
std::vector<at::Tensor> op_relu(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 1);
  return {at::relu(in[0])};
}
std::vector<at::Tensor> op_relu6(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 1);
  return {at::clamp(in[0], 0, 6)};
}
std::vector<at::Tensor> op_sigmoid(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 1);
  return {at::sigmoid(in[0])};
}

std::vector<at::Tensor> op_cast(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 1);
  return {in[0].to(scalar_type(dtype_from_tf(n.attr_type("DstT", "DT_FLOAT"), "node '" + n.name + "' DstT")))};
}

std::int64_t normalise_axis(const Node& n, std::int64_t axis, std::int64_t rank) {
  if (axis < -rank || axis >= rank)
    n.fail("axis " + std::to_string(axis) + " out of range for rank " + std::to_string(rank));
  return axis < 0 ? axis + rank : axis;
}

std::vector<at::Tensor> op_mean(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 2);
  std::vector<std::int64_t> axes = int_values(n, in[1], "reduction_indices");
  for (auto& a : axes) a = normalise_axis(n, a, in[0].dim());
  return {at::mean(in[0], axes, n.attr_bool("keep_dims", false))};
}

std::vector<at::Tensor> op_concat(const Node& n, const std::vector<at::Tensor>& in) {
  const auto count = static_cast<size_t>(n.attr_int("N", static_cast<std::int64_t>(in.size()) - 1));
  need_inputs(n, in, count + 1);
  const std::int64_t axis = normalise_axis(n, int_scalar(n, in[count], "axis"), in[0].dim());
  return {at::cat(std::vector<at::Tensor>(in.begin(), in.begin() + static_cast<std::ptrdiff_t>(count)), axis)};
}

std::vector<at::Tensor> op_reshape(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 2);
  return {in[0].reshape(int_values(n, in[1], "shape"))};
}

std::vector<at::Tensor> op_expand_dims(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 2);
  std::int64_t axis = int_scalar(n, in[1], "axis");
  const std::int64_t rank = in[0].dim() + 1;
  if (axis < -rank || axis >= rank) n.fail("axis " + std::to_string(axis) + " out of range");
  return {in[0].unsqueeze(axis < 0 ? axis + rank : axis)};
}

std::vector<at::Tensor> op_strided_slice(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 4);
  const auto begin = int_values(n, in[1], "begin"), end = int_values(n, in[2], "end"),
             strides = int_values(n, in[3], "strides");
  if (begin.size() != end.size() || begin.size() != strides.size()) n.fail("begin, end and strides differ in length");
  const std::int64_t bm = n.attr_int("begin_mask", 0), em = n.attr_int("end_mask", 0),
                     nm = n.attr_int("new_axis_mask", 0), sm = n.attr_int("shrink_axis_mask", 0);
  if (n.attr_int("ellipsis_mask", 0) != 0) n.fail("ellipsis_mask is not supported");
  at::Tensor x = in[0];
  std::int64_t dim = 0;  // the axis of x the next spec applies to
  for (size_t i = 0; i < begin.size(); ++i) {
    const std::int64_t bit = std::int64_t{1} << i;
    if (nm & bit) {
      x = x.unsqueeze(dim++);
      continue;
    }
    if (dim >= x.dim()) n.fail("slice spec longer than the input's rank");
    const std::int64_t size = x.size(dim);
    if (sm & bit) {
      std::int64_t b = begin[i] < 0 ? begin[i] + size : begin[i];
      if (b < 0 || b >= size) n.fail("index " + std::to_string(begin[i]) + " out of range");
      x = x.select(dim, b);
      continue;
    }
    if (strides[i] <= 0) n.fail("only positive strides are supported");
    std::int64_t b = (bm & bit) ? 0 : (begin[i] < 0 ? begin[i] + size : begin[i]);
    std::int64_t e = (em & bit) ? size : (end[i] < 0 ? end[i] + size : end[i]);
    b = std::clamp<std::int64_t>(b, 0, size);
    e = std::clamp<std::int64_t>(e, b, size);
    x = x.slice(dim++, b, e, strides[i]);
  }
  return {x};
}

std::vector<at::Tensor> op_gather(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 3);
  const at::Tensor& params = in[0];
  const std::int64_t axis = normalise_axis(n, int_scalar(n, in[2], "axis"), params.dim());
  const at::Tensor idx = in[1].to(at::kLong);
  if (idx.numel() && (idx.min().item<std::int64_t>() < 0 || idx.max().item<std::int64_t>() >= params.size(axis)))
    n.fail("index out of range [0, " + std::to_string(params.size(axis)) + ")");
  std::vector<std::int64_t> shape(params.sizes().begin(), params.sizes().begin() + axis);
  shape.insert(shape.end(), idx.sizes().begin(), idx.sizes().end());
  shape.insert(shape.end(), params.sizes().begin() + axis + 1, params.sizes().end());
  return {params.index_select(axis, idx.reshape({-1})).reshape(shape)};
}

std::vector<at::Tensor> op_topk(const Node& n, const std::vector<at::Tensor>& in) {
  need_inputs(n, in, 2);
  const std::int64_t k = int_scalar(n, in[1], "k");
  if (k < 0 || k > in[0].size(-1)) n.fail("k = " + std::to_string(k) + " exceeds the last dimension");
  auto [values, indices] = at::topk(in[0], k, -1, true, true);
  return {values, indices.to(at::kInt)};
}

std::vector<at::Tensor> op_placeholder(const Node& n, const std::vector<at::Tensor>&) {
  n.fail("is a graph input and was not fed");
}
std::vector<at::Tensor> op_const(const Node& n, const std::vector<at::Tensor>&) { return {n.value}; }

const std::map<std::string, OpFn>& op_table() {
  static const std::map<std::string, OpFn> table = {
      {"Add", op_add},
      {"AddV2", op_add},
      {"Cast", op_cast},
      {"ConcatV2", op_concat},
      {"Const", op_const},
      {"Conv2D", op_conv},
      {"DepthwiseConv2dNative", op_conv},
      {"Equal", op_equal},
      {"ExpandDims", op_expand_dims},
      {"FloorDiv", op_floordiv},
      {"FloorMod", op_floormod},
      {"FusedDepthwiseConv2dNative", op_conv},
      {"GatherV2", op_gather},
      {"Identity", op_identity},
      {"MaxPool", op_maxpool},
      {"Mean", op_mean},
      {"Mul", op_mul},
      {"Placeholder", op_placeholder},
      {"Relu", op_relu},
      {"Relu6", op_relu6},
      {"ResizeBilinear", op_resize_bilinear},
      {"Reshape", op_reshape},
      {"Sigmoid", op_sigmoid},
      {"StridedSlice", op_strided_slice},
      {"Sub", op_sub},
      {"TopKV2", op_topk},
      {"_FusedConv2D", op_conv},
  };
  return table;
}

bool is_conv(const std::string& op) { return op_table().at(op) == op_conv; }

// Window attributes of convolution and pooling nodes; anything this executor cannot honour
// fails here, at load time, naming the node.
void parse_window(Node& n) {
  const std::string fmt = n.attr_string("data_format", "NHWC");
  if (fmt != "NHWC") n.fail("data_format " + fmt + " is not supported (NHWC only)");
  const auto strides = n.attr_ints("strides");
  if (strides.size() == 4) {
    if (strides[0] != 1 || strides[3] != 1) n.fail("strides must be 1 on the batch and channel axes");
    n.window.stride_h = static_cast<int>(strides[1]);
    n.window.stride_w = static_cast<int>(strides[2]);
  }
  const auto dil = n.attr_ints("dilations");
  if (dil.size() == 4) {
    n.window.dil_h = static_cast<int>(dil[1]);
    n.window.dil_w = static_cast<int>(dil[2]);
  }
  const std::string pad = n.attr_string("padding", "VALID");
  if (pad == "SAME") {
    n.window.padding = Padding::same;
  } else if (pad == "VALID") {
    n.window.padding = Padding::valid;
  } else if (pad == "EXPLICIT") {
    n.window.padding = Padding::explicit_;
    const auto e = n.attr_ints("explicit_paddings");  // (before, after) per NHWC axis
    if (e.size() != 8) n.fail("EXPLICIT padding needs 8 explicit_paddings");
    n.window.explicit_pads[0] = e[2];
    n.window.explicit_pads[1] = e[3];
    n.window.explicit_pads[2] = e[4];
    n.window.explicit_pads[3] = e[5];
  } else {
    n.fail("padding " + pad + " is not supported");
  }
  if (n.op == "MaxPool") {
    const auto k = n.attr_ints("ksize");
    if (k.size() != 4 || k[0] != 1 || k[3] != 1) n.fail("ksize must be [1, kh, kw, 1]");
    n.window.k_h = static_cast<int>(k[1]);
    n.window.k_w = static_cast<int>(k[2]);
  }
  if (n.op == "_FusedConv2D" || n.op == "FusedDepthwiseConv2dNative") {
    const auto fused = n.attr_strings("fused_ops");
    for (size_t i = 0; i < fused.size(); ++i) {
      if (i == 0 && fused[i] == "BiasAdd")
        n.window.bias = true;
      else if (i == 1 && fused[i] == "Relu")
        n.window.relu = true;
      else if (i == 1 && fused[i] == "Relu6")
        n.window.relu6 = true;
      else
        n.fail("fused op " + fused[i] + " is not supported (BiasAdd, then Relu or Relu6)");
    }
    const std::int64_t args = n.attr_int("num_args", n.window.bias ? 1 : 0);
    if (args != (n.window.bias ? 1 : 0)) n.fail("num_args " + std::to_string(args) + " does not match its fused ops");
  }
}

}  // namespace

// ---------------------------------------------------------------- Graph

struct Graph::Impl {
  fs::path path;
  std::vector<Node> nodes;
  std::vector<NodeInfo> infos;
  std::unordered_map<std::string, int> index;
  std::vector<int> order;  // topological
  std::vector<std::string> inputs, outputs;
  std::map<std::string, std::vector<std::int64_t>> input_shapes;

  int find(const std::string& name) const {
    auto it = index.find(name);
    return it == index.end() ? -1 : it->second;
  }
  Input parse_ref(const std::string& ref) const {
    Input in;
    std::string name = ref;
    const auto colon = ref.rfind(':');
    if (colon != std::string::npos && colon + 1 < ref.size() &&
        std::all_of(ref.begin() + static_cast<std::ptrdiff_t>(colon) + 1, ref.end(), ::isdigit)) {
      name = ref.substr(0, colon);
      in.output = std::stoi(ref.substr(colon + 1));
    }
    in.node = find(name);
    return in;
  }
  // The filter of a convolution whose filter is a Const, in ATen's layout, made once.
  void prepare(Node& n) {
    if (!is_conv(n.op) || n.inputs.size() < 2) return;
    const Node& f = nodes[n.inputs[1].node];
    if (f.op != "Const") return;
    const at::Tensor w = f.value;
    if (w.dim() != 4) n.fail("filter must be 4-D [kh, kw, in, out]");
    if (n.op.find("Depthwise") != std::string::npos) {
      // TF's output channel c * multiplier + m is ATen's group c, filter m.
      n.groups = static_cast<int>(w.size(2));
      n.weight = w.reshape({w.size(0), w.size(1), w.size(2) * w.size(3)}).permute({2, 0, 1}).unsqueeze(1).contiguous();
    } else {
      n.weight = w.permute({3, 2, 0, 1}).contiguous();
    }
  }
  void load(const fs::path& file);
  void load_weights(const json& manifest, const std::string& where);
};

namespace {

std::string read_bytes(const fs::path& file, const std::string& what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot open " + what + (fs::exists(file) ? "" : " (no such file)"));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

void Graph::Impl::load(const fs::path& file) {
  path = file;
  const std::string where = file.string();
  const std::string text = read_bytes(file, "TF.js model");
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(where + ": corrupt JSON: " + e.what());
  }
  try {
    if (!doc.is_object() || !doc.contains("modelTopology") || !doc["modelTopology"].contains("node"))
      throw Error(where + ": not a TF.js graph model (no modelTopology.node)");
    const json& jn = doc["modelTopology"]["node"];
    nodes.reserve(jn.size());
    for (const auto& j : jn) {
      Node n;
      n.name = j.at("name").get<std::string>();
      n.op = j.at("op").get<std::string>();
      if (j.contains("attr")) n.attr = j["attr"];
      if (j.contains("input"))
        for (const auto& s : j["input"]) {
          const std::string ref = s.get<std::string>();
          if (!ref.empty() && ref[0] != '^') n.input_names.push_back(ref);
        }
      if (index.count(n.name)) throw Error(where + ": node '" + n.name + "' appears twice");
      index[n.name] = static_cast<int>(nodes.size());
      nodes.push_back(std::move(n));
    }
    std::string unknown;
    for (Node& n : nodes) {
      auto it = op_table().find(n.op);
      if (it == op_table().end()) {
        std::string ops;
        for (const auto& [name, fn] : op_table()) ops += (ops.empty() ? "" : ", ") + name;
        throw Error(where + ": node '" + n.name + "' uses op '" + n.op +
                    "', which this TF.js loader does not implement (it implements " + ops + ")");
      }
      n.fn = it->second;
      for (const auto& ref : n.input_names) {
        const Input in = parse_ref(ref);
        if (in.node < 0) throw Error(where + ": node '" + n.name + "' reads '" + ref + "', which is not in the graph");
        n.inputs.push_back(in);
      }
      if (is_conv(n.op) || n.op == "MaxPool") {
        try {
          parse_window(n);
        } catch (const Error& e) {
          throw Error(where + ": " + e.what());
        }
      }
      infos.push_back({n.name, n.op, n.input_names});
    }
    if (doc.contains("signature")) {
      const json& sig = doc["signature"];
      auto names = [&](const char* key, std::vector<std::string>& out) {
        if (!sig.contains(key)) return;
        for (auto it = sig[key].begin(); it != sig[key].end(); ++it) {
          const std::string name = it.value().value("name", it.key());
          out.push_back(name);
          std::vector<std::int64_t> shape;
          if (it.value().contains("tensorShape") && it.value()["tensorShape"].contains("dim"))
            for (const auto& d : it.value()["tensorShape"]["dim"])
              shape.push_back(d.contains("size") ? std::stoll(d["size"].get<std::string>()) : -1);
          input_shapes[name] = shape;
        }
      };
      names("inputs", inputs);
      names("outputs", outputs);
    }
    if (inputs.empty())
      for (const Node& n : nodes)
        if (n.op == "Placeholder") inputs.push_back(n.name);
    if (!doc.contains("weightsManifest")) throw Error(where + ": no weightsManifest");
    load_weights(doc["weightsManifest"], where);
  } catch (const json::exception& e) {
    throw Error(where + ": malformed TF.js model: " + e.what());
  }
  for (Node& n : nodes) {
    if (n.op == "Const" && !n.value.defined())
      throw Error(where + ": Const node '" + n.name + "' has no weight in the manifest");
    try {
      prepare(n);
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
  }
  // Topological order (inputs before consumers), by depth-first search from every node.
  std::vector<char> state(nodes.size(), 0);
  order.reserve(nodes.size());
  for (size_t root = 0; root < nodes.size(); ++root) {
    if (state[root]) continue;
    std::vector<std::pair<int, size_t>> stack = {{static_cast<int>(root), 0}};
    state[root] = 1;
    while (!stack.empty()) {
      auto& [v, next] = stack.back();
      if (next < nodes[v].inputs.size()) {
        const int u = nodes[v].inputs[next++].node;
        if (state[u] == 1) throw Error(where + ": the graph has a cycle through node '" + nodes[u].name + "'");
        if (state[u] == 0) {
          state[u] = 1;
          stack.emplace_back(u, 0);
        }
      } else {
        state[v] = 2;
        order.push_back(v);
        stack.pop_back();
      }
    }
  }
}

void Graph::Impl::load_weights(const json& manifest, const std::string& where) {
  const fs::path dir = path.parent_path();
  for (const auto& group : manifest) {
    // A group's files are one byte stream cut into shards; weights follow each other in it.
    std::string bytes;
    std::vector<std::pair<std::size_t, fs::path>> shard_end;
    for (const auto& p : group.at("paths")) {
      const fs::path file = dir / p.get<std::string>();
      bytes += read_bytes(file, "weight file named by " + where);
      shard_end.emplace_back(bytes.size(), file);
    }
    auto file_at = [&](std::size_t offset) {
      for (const auto& [end, file] : shard_end)
        if (offset < end) return file.string();
      return shard_end.empty() ? std::string("(no file)") : shard_end.back().second.string();
    };
    std::size_t offset = 0;
    for (const auto& w : group.at("weights")) {
      const std::string name = w.at("name").get<std::string>();
      std::vector<std::int64_t> shape;
      for (const auto& d : w.at("shape")) shape.push_back(d.get<std::int64_t>());
      std::int64_t count = 1;
      for (auto d : shape) count *= d;
      const std::string dtype = w.at("dtype").get<std::string>();
      std::string stored = dtype;
      float scale = 1, min = 0;
      if (w.contains("quantization")) {
        const json& q = w["quantization"];
        stored = q.at("dtype").get<std::string>();
        if (stored == "uint8" || stored == "uint16") {
          scale = q.at("scale").get<float>();
          min = q.at("min").get<float>();
        } else if (stored != "float16") {
          throw Error(where + ": weight '" + name + "' uses quantization " + stored + " (float16, uint8, uint16)");
        }
      }
      const std::size_t item = stored == "uint8" || stored == "bool"       ? 1
                               : stored == "float16" || stored == "uint16" ? 2
                                                                           : 4;
      if (stored != "float32" && stored != "int32" && stored != "bool" && item == 4)
        throw Error(where + ": weight '" + name + "' has dtype " + stored + " (float32, int32, bool)");
      const std::size_t need = item * static_cast<std::size_t>(count);
      if (offset + need > bytes.size())
        throw Error(file_at(offset) + ": weight '" + name + "' needs bytes [" + std::to_string(offset) + ", " +
                    std::to_string(offset + need) + ") of its group, but the weight files of " + where + " hold only " +
                    std::to_string(bytes.size()) + " bytes (truncated or not the file the manifest describes)");
      const char* src = bytes.data() + offset;
      std::vector<float> values(static_cast<std::size_t>(count));
      for (std::int64_t i = 0; i < count; ++i) {
        if (stored == "float16") {
          std::uint16_t h;
          std::memcpy(&h, src + 2 * i, 2);
          values[i] = half_to_float(h);
        } else if (stored == "uint8") {
          values[i] = static_cast<float>(static_cast<std::uint8_t>(src[i])) * scale + min;
        } else if (stored == "uint16") {
          std::uint16_t u;
          std::memcpy(&u, src + 2 * i, 2);
          values[i] = static_cast<float>(u) * scale + min;
        } else if (stored == "int32") {
          std::int32_t v;
          std::memcpy(&v, src + 4 * i, 4);
          values[i] = static_cast<float>(v);
        } else if (stored == "bool") {
          values[i] = src[i] ? 1.0f : 0.0f;
        } else {
          std::memcpy(&values[i], src + 4 * i, 4);
        }
      }
      offset += need;
      at::Tensor t = at::from_blob(values.data(), shape, at::kFloat).clone();
      if (dtype == "int32")
        t = t.to(at::kInt);
      else if (dtype == "bool")
        t = t.to(at::kBool);
      const int id = find(name);
      if (id >= 0 && nodes[id].op == "Const") nodes[id].value = t;
    }
    if (offset != bytes.size())
      throw Error((shard_end.empty() ? where : shard_end.back().second.string()) + ": holds " +
                  std::to_string(bytes.size()) + " bytes but the manifest of " + where + " describes " +
                  std::to_string(offset) + " (not the weight file of this model)");
  }
}

Graph::Graph(const fs::path& model_json) : impl_(std::make_unique<Impl>()) { impl_->load(model_json); }
Graph::~Graph() = default;
Graph::Graph(Graph&&) noexcept = default;
Graph& Graph::operator=(Graph&&) noexcept = default;

const fs::path& Graph::path() const { return impl_->path; }
const std::vector<NodeInfo>& Graph::nodes() const { return impl_->infos; }
const std::vector<std::string>& Graph::input_names() const { return impl_->inputs; }
const std::vector<std::string>& Graph::output_names() const { return impl_->outputs; }

std::vector<std::int64_t> Graph::input_shape(const std::string& name) const {
  auto it = impl_->input_shapes.find(name);
  if (it != impl_->input_shapes.end()) return it->second;
  throw Error(impl_->path.string() + ": no signature entry '" + name + "'");
}

HostTensor Graph::constant(const std::string& node) const {
  const int id = impl_->find(node);
  if (id < 0 || impl_->nodes[id].op != "Const")
    throw Error(impl_->path.string() + ": '" + node + "' is not a Const node");
  return to_host(impl_->nodes[id].value);
}

void Graph::set_constant(const std::string& node, const HostTensor& value) {
  const int id = impl_->find(node);
  if (id < 0 || impl_->nodes[id].op != "Const")
    throw Error(impl_->path.string() + ": '" + node + "' is not a Const node");
  impl_->nodes[id].value = to_aten(value);
  for (Node& n : impl_->nodes)
    if (n.inputs.size() >= 2 && n.inputs[1].node == id) {
      n.weight = at::Tensor();
      impl_->prepare(n);
    }
}

std::vector<HostTensor> Graph::run(const std::vector<std::pair<std::string, HostTensor>>& feeds,
                                   const std::vector<std::string>& fetches) const {
  const Impl& g = *impl_;
  c10::InferenceMode inference;
  std::vector<std::vector<at::Tensor>> values(g.nodes.size());
  std::vector<char> fed(g.nodes.size(), 0);
  for (const auto& [name, tensor] : feeds) {
    const int id = g.find(name);
    if (id < 0 || g.nodes[id].op != "Placeholder")
      throw Error(g.path.string() + ": feed '" + name + "' is not an input (Placeholder) of the graph");
    values[id] = {to_aten(tensor)};
    fed[id] = 1;
  }
  // Nodes the fetches need, and how many needed consumers each value has (freed after its last).
  std::vector<Input> targets;
  std::vector<int> uses(g.nodes.size(), 0);
  std::vector<char> needed(g.nodes.size(), 0);
  std::vector<int> stack;
  for (const auto& f : fetches) {
    const Input in = g.parse_ref(f);
    if (in.node < 0) throw Error(g.path.string() + ": fetch '" + f + "' names no node of the graph");
    targets.push_back(in);
    ++uses[in.node];
    if (!needed[in.node]) {
      needed[in.node] = 1;
      stack.push_back(in.node);
    }
  }
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    if (fed[v]) continue;
    for (const Input& in : g.nodes[v].inputs) {
      ++uses[in.node];
      if (!needed[in.node]) {
        needed[in.node] = 1;
        stack.push_back(in.node);
      }
    }
  }
  for (const int v : g.order) {
    if (!needed[v] || fed[v]) continue;
    const Node& n = g.nodes[v];
    std::vector<at::Tensor> args;
    args.reserve(n.inputs.size());
    for (const Input& in : n.inputs) {
      const auto& out = values[in.node];
      if (in.output >= static_cast<int>(out.size()))
        n.fail("reads output " + std::to_string(in.output) + " of '" + g.nodes[in.node].name + "', which has " +
               std::to_string(out.size()));
      args.push_back(out[in.output]);
    }
    try {
      values[v] = n.fn(n, args);
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      std::string what = e.what();
      what = what.substr(0, what.find('\n'));
      n.fail(what);
    }
    for (const Input& in : n.inputs)
      if (--uses[in.node] == 0 && g.nodes[in.node].op != "Const") values[in.node].clear();
  }
  std::vector<HostTensor> out;
  out.reserve(targets.size());
  for (size_t i = 0; i < targets.size(); ++i) {
    const auto& vals = values[targets[i].node];
    if (targets[i].output >= static_cast<int>(vals.size()))
      throw Error(g.path.string() + ": fetch '" + fetches[i] + "': node has " + std::to_string(vals.size()) +
                  " outputs");
    out.push_back(to_host(vals[targets[i].output]));
  }
  return out;
}

std::vector<HostTensor> Graph::run_outputs(const std::vector<std::pair<std::string, HostTensor>>& feeds) const {
  return run(feeds, impl_->outputs);
}

std::vector<std::string> Graph::supported_ops() {
  std::vector<std::string> ops;
  for (const auto& [name, fn] : op_table()) ops.push_back(name);
  return ops;
}

void Graph::set_threads(int threads) { at::set_num_threads(std::max(1, threads)); }

}  // namespace qnav::tfjs
