#pragma once
// Plain image containers shared by all stages. They carry no OpenCV or Torch types so that
// framework headers stay light; plugins wrap the buffers without copying (cv::Mat, torch::from_blob).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace qnav {

// Row-major image with interleaved channels.
template <class T, int Channels>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<T> data;  // width * height * Channels values

  Image() = default;
  Image(int w, int h, T fill = T{}) : width(w), height(h), data(static_cast<size_t>(w) * h * Channels, fill) {}
  static constexpr int channels() { return Channels; }
  bool empty() const { return data.empty(); }
  T* at(int u, int v) { return data.data() + (static_cast<size_t>(v) * width + u) * Channels; }
  const T* at(int u, int v) const { return data.data() + (static_cast<size_t>(v) * width + u) * Channels; }
};

using ImageRGB = Image<std::uint8_t, 3>;   // 8-bit RGB
using DepthImage = Image<float, 1>;        // metric z-depth in metres; NaN or 0 = no reading
using InstanceImage = Image<std::int32_t, 1>;  // simulator ground truth only (-1 = background)
using MaskImage = Image<std::uint8_t, 1>;      // a binary object mask (non-zero = object)

}  // namespace qnav
