#include "qnav/image_io.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>

#include "qnav/error.hpp"

namespace qnav {

ImageRGB read_image_rgb(const std::filesystem::path& file) {
  const cv::Mat bgr = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) throw Error(file.string() + ": cannot read image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  ImageRGB out(rgb.cols, rgb.rows);
  for (int v = 0; v < rgb.rows; ++v) std::memcpy(out.at(0, v), rgb.ptr(v), static_cast<size_t>(rgb.cols) * 3);
  return out;
}

void write_png(const std::filesystem::path& file, const ImageRGB& image) {
  if (image.empty()) throw Error(file.string() + ": refusing to write an empty image");
  if (!file.parent_path().empty()) std::filesystem::create_directories(file.parent_path());
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  if (!cv::imwrite(file.string(), bgr)) throw Error(file.string() + ": cannot write PNG");
}

}  // namespace qnav
