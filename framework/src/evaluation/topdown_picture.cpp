#include "qnav/evaluation/topdown_picture.hpp"

#include <cstring>
#include <opencv2/imgproc.hpp>

namespace qnav {

namespace {
cv::Mat to_mat(const ImageRGB& img) {
  cv::Mat m(img.height, img.width, CV_8UC3);
  std::memcpy(m.data, img.data.data(), img.data.size());
  return m;
}
}  // namespace

ImageRGB draw_topdown_picture(const TopDownMap& map, const EpisodeRecord& r, const ObjectInstance* goal,
                              const Episode& episode, const ImageRGB& goal_image, const ImageRGB& final_view) {
  if (map.image.empty()) return {};
  // Scale the plan so it is at least 512 px tall; draw in RGB order throughout.
  const int scale = std::max(1, (512 + map.image.height - 1) / map.image.height);
  cv::Mat plan;
  cv::resize(to_mat(map.image), plan, cv::Size(), scale, scale, cv::INTER_NEAREST);
  const int rows = plan.rows;
  const double res = map.resolution / scale;
  auto px = [&](const Eigen::Vector3d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() - map.origin.x()) / res)),
                     rows - 1 - static_cast<int>(std::lround((p.y() - map.origin.y()) / res)));
  };
  if (goal) {
    const Eigen::Vector3d lo = goal->box.min(), hi = goal->box.max();
    cv::rectangle(plan, px(Eigen::Vector3d(lo.x(), hi.y(), 0)), px(Eigen::Vector3d(hi.x(), lo.y(), 0)),
                  cv::Scalar(220, 30, 30), cv::FILLED);
  }
  std::vector<cv::Point> path;
  for (const auto& p : r.trajectory) path.push_back(px(p));
  if (path.size() >= 2) cv::polylines(plan, path, false, cv::Scalar(30, 90, 230), 3, cv::LINE_AA);
  cv::circle(plan, px(episode.start.position), 9, cv::Scalar(30, 170, 40), cv::FILLED, cv::LINE_AA);
  const cv::Point end = px(r.final_pose.position);
  const double yaw = r.final_pose.yaw();
  const cv::Point tip = end + cv::Point(static_cast<int>(28 * std::cos(yaw)), static_cast<int>(-28 * std::sin(yaw)));
  cv::arrowedLine(plan, end, tip, cv::Scalar(20, 20, 140), 3, cv::LINE_AA, 0, 0.35);

  // Goal image and final view stacked on the right, at the plan's height.
  const int side = rows / 2;
  cv::Mat column(rows, side, CV_8UC3, cv::Scalar(255, 255, 255));
  auto paste = [&](const ImageRGB& img, int y, const char* label) {
    if (img.empty()) return;
    cv::Mat scaled;
    cv::resize(to_mat(img), scaled, cv::Size(side - 8, side - 8), 0, 0, cv::INTER_AREA);
    scaled.copyTo(column(cv::Rect(4, y + 4, side - 8, side - 8)));
    cv::putText(column, label, cv::Point(10, y + 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 0), 2, cv::LINE_AA);
  };
  paste(goal_image, 0, "goal image");
  paste(final_view, side, "final view");
  cv::Mat body;
  cv::hconcat(plan, column, body);
  cv::Mat header(34, body.cols, CV_8UC3, cv::Scalar(250, 250, 250));
  const std::string text = r.episode_id + " (" + to_string(r.difficulty) + ", " + r.object_category + ")  " +
                           (r.success ? "SUCCESS" : "FAIL: " + std::string(to_string(r.termination))) +
                           cv::format("  P=%.1f m  L=%.1f m  SPL=%.2f  final distance %.2f m", r.path_length,
                                      r.geodesic_distance, r.spl, r.final_distance);
  cv::putText(header, text, cv::Point(8, 23), cv::FONT_HERSHEY_SIMPLEX, 0.6,
              r.success ? cv::Scalar(0, 120, 0) : cv::Scalar(170, 0, 0), 1, cv::LINE_AA);
  cv::Mat out;
  cv::vconcat(header, body, out);
  ImageRGB img(out.cols, out.rows);
  std::memcpy(img.data.data(), out.data, img.data.size());
  return img;
}

}  // namespace qnav
