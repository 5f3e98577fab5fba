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

ImageRGB to_image(const cv::Mat& m) {
  ImageRGB img(m.cols, m.rows);
  std::memcpy(img.data.data(), m.data, img.data.size());
  return img;
}

// The floor plan scaled to at least 512 px tall, with a world-to-pixel map; drawn in RGB order.
struct Plan {
  cv::Mat image;
  double res = 0.05;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  cv::Point px(const Eigen::Vector3d& p) const {
    return cv::Point(static_cast<int>(std::lround((p.x() - origin.x()) / res)),
                     image.rows - 1 - static_cast<int>(std::lround((p.y() - origin.y()) / res)));
  }
};

Plan scaled_plan(const TopDownMap& map) {
  Plan plan;
  const int scale = std::max(1, (512 + map.image.height - 1) / map.image.height);
  cv::resize(to_mat(map.image), plan.image, cv::Size(), scale, scale, cv::INTER_NEAREST);
  plan.res = map.resolution / scale;
  plan.origin = map.origin;
  return plan;
}

// The flown path, the start (green disc) and the final pose (arrow).
void draw_flight(Plan& plan, const std::vector<Eigen::Vector3d>& trajectory, const Eigen::Vector3d& start,
                 const Pose& final_pose) {
  std::vector<cv::Point> path;
  for (const auto& p : trajectory) path.push_back(plan.px(p));
  if (path.size() >= 2) cv::polylines(plan.image, path, false, cv::Scalar(30, 90, 230), 3, cv::LINE_AA);
  cv::circle(plan.image, plan.px(start), 9, cv::Scalar(30, 170, 40), cv::FILLED, cv::LINE_AA);
  const cv::Point end = plan.px(final_pose.position);
  const double yaw = final_pose.yaw();
  const cv::Point tip = end + cv::Point(static_cast<int>(28 * std::cos(yaw)), static_cast<int>(-28 * std::sin(yaw)));
  cv::arrowedLine(plan.image, end, tip, cv::Scalar(20, 20, 140), 3, cv::LINE_AA, 0, 0.35);
}

ImageRGB with_header(const cv::Mat& body, const std::string& text, const cv::Scalar& colour) {
  cv::Mat header(34, body.cols, CV_8UC3, cv::Scalar(250, 250, 250));
  cv::putText(header, text, cv::Point(8, 23), cv::FONT_HERSHEY_SIMPLEX, 0.6, colour, 1, cv::LINE_AA);
  cv::Mat out;
  cv::vconcat(header, body, out);
  return to_image(out);
}
}  // namespace

ImageRGB draw_topdown_picture(const TopDownMap& map, const EpisodeRecord& r, const ObjectInstance* goal,
                              const Episode& episode, const ImageRGB& goal_image, const ImageRGB& final_view) {
  if (map.image.empty()) return {};
  Plan plan = scaled_plan(map);
  if (goal) {
    const Eigen::Vector3d lo = goal->box.min(), hi = goal->box.max();
    cv::rectangle(plan.image, plan.px(Eigen::Vector3d(lo.x(), hi.y(), 0)), plan.px(Eigen::Vector3d(hi.x(), lo.y(), 0)),
                  cv::Scalar(220, 30, 30), cv::FILLED);
  }
  draw_flight(plan, r.trajectory, episode.start.position, r.final_pose);

  // Goal image and final view stacked on the right, at the plan's height.
  const int rows = plan.image.rows, side = rows / 2;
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
  cv::hconcat(plan.image, column, body);
  const std::string text = r.episode_id + " (" + to_string(r.difficulty) + ", " + r.object_category + ")  " +
                           (r.success ? "SUCCESS" : "FAIL: " + std::string(to_string(r.termination))) +
                           cv::format("  P=%.1f m  L=%.1f m  SPL=%.2f  final distance %.2f m", r.path_length,
                                      r.geodesic_distance, r.spl, r.final_distance);
  return with_header(body, text, r.success ? cv::Scalar(0, 120, 0) : cv::Scalar(170, 0, 0));
}

ImageRGB draw_exploration_picture(const TopDownMap& map, const std::vector<Eigen::Vector3d>& trajectory,
                                  const Eigen::Vector3d& start, const Pose& final_pose,
                                  const std::vector<Eigen::Vector3d>& unseen, double unseen_size,
                                  const std::string& title) {
  if (map.image.empty()) return {};
  Plan plan = scaled_plan(map);
  // Reachable free space the map never observed, at any height: orange squares under the path.
  const double half = 0.5 * unseen_size;
  for (const auto& p : unseen)
    cv::rectangle(plan.image, plan.px(p + Eigen::Vector3d(-half, half, 0)), plan.px(p + Eigen::Vector3d(half, -half, 0)),
                  cv::Scalar(250, 160, 40), cv::FILLED);
  draw_flight(plan, trajectory, start, final_pose);
  return with_header(plan.image, title, cv::Scalar(30, 30, 30));
}

}  // namespace qnav
