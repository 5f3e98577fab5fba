#include "qnav/evaluation/topdown_picture.hpp"

#include <cstring>
#include <opencv2/imgproc.hpp>

namespace qnav {

ImageRGB draw_topdown_picture(const TopDownMap& map, const EpisodeRecord& r, const ObjectInstance* goal,
                              const Episode& episode) {
  if (map.image.empty()) return {};
  const int rows = map.image.height, cols = map.image.width;
  cv::Mat img(rows, cols, CV_8UC3);
  std::memcpy(img.data, map.image.data.data(), map.image.data.size());  // RGB order throughout
  auto px = [&](const Eigen::Vector3d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() - map.origin.x()) / map.resolution)),
                     rows - 1 - static_cast<int>(std::lround((p.y() - map.origin.y()) / map.resolution)));
  };
  const int scale = std::max(1, cols / 400);
  if (goal) {
    const Eigen::Vector3d lo = goal->box.min(), hi = goal->box.max();
    cv::rectangle(img, px(Eigen::Vector3d(lo.x(), hi.y(), 0)), px(Eigen::Vector3d(hi.x(), lo.y(), 0)),
                  cv::Scalar(220, 30, 30), cv::FILLED);
  }
  std::vector<cv::Point> path;
  for (const auto& p : r.trajectory) path.push_back(px(p));
  if (path.size() >= 2) cv::polylines(img, path, false, cv::Scalar(30, 90, 230), scale + 1, cv::LINE_AA);
  cv::circle(img, px(episode.start.position), 4 * scale, cv::Scalar(30, 170, 40), cv::FILLED, cv::LINE_AA);
  const cv::Point end = px(r.final_pose.position);
  const double yaw = r.final_pose.yaw();
  const cv::Point tip = end + cv::Point(static_cast<int>(12 * scale * std::cos(yaw)),
                                        static_cast<int>(-12 * scale * std::sin(yaw)));
  cv::arrowedLine(img, end, tip, cv::Scalar(20, 20, 140), scale + 1, cv::LINE_AA, 0, 0.4);
  const std::string text = r.episode_id + "  " + (r.success ? "SUCCESS" : "FAIL: " + std::string(to_string(r.termination))) +
                           "  P=" + cv::format("%.1f", r.path_length) + " m  L=" + cv::format("%.1f", r.geodesic_distance) +
                           " m";
  cv::putText(img, text, cv::Point(6, 16 * scale), cv::FONT_HERSHEY_SIMPLEX, 0.45 * scale, cv::Scalar(0, 0, 0), scale,
              cv::LINE_AA);
  ImageRGB out(cols, rows);
  std::memcpy(out.data.data(), img.data, out.data.size());
  return out;
}

}  // namespace qnav
