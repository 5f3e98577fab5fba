#include "qnav/evaluation/flight_picture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/imgproc.hpp>

namespace qnav {

namespace {

// One panel: the curves of `flown` and `reference` against t, the limit dashed.
void draw_panel(cv::Mat& img, const cv::Rect& box, const std::vector<TelemetrySample>& tel, bool speed, double limit,
                double t_end, const char* label) {
  double top = limit * 1.6;
  for (const auto& s : tel) top = std::max(top, 1.05 * (speed ? std::max(s.speed, s.reference_speed)
                                                              : std::max(s.acceleration, s.reference_acceleration)));
  auto px = [&](double t, double y) {
    return cv::Point(box.x + static_cast<int>(std::lround(box.width * t / t_end)),
                     box.y + box.height - static_cast<int>(std::lround(box.height * std::min(y, top) / top)));
  };
  const cv::Scalar axis(90, 90, 90), flown(30, 90, 200), ref(230, 140, 40), lim(200, 40, 40);
  cv::rectangle(img, box, axis, 1);
  // The limit, dashed.
  for (double t = 0; t < t_end; t += t_end / 120) cv::line(img, px(t, limit), px(std::min(t_end, t + t_end / 240), limit), lim, 1);
  std::vector<cv::Point> a, b;
  for (const auto& s : tel) {
    a.push_back(px(s.t, speed ? s.speed : s.acceleration));
    b.push_back(px(s.t, speed ? s.reference_speed : s.reference_acceleration));
  }
  cv::polylines(img, b, false, ref, 1, cv::LINE_AA);
  cv::polylines(img, a, false, flown, 2, cv::LINE_AA);
  char text[128];
  double peak = 0;
  for (const auto& s : tel) peak = std::max(peak, speed ? s.speed : s.acceleration);
  std::snprintf(text, sizeof text, "%s: flown max %.2f, limit %.2f (axis 0..%.1f)", label, peak, limit, top);
  cv::putText(img, text, cv::Point(box.x + 6, box.y + 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 20, 20), 1,
              cv::LINE_AA);
}

}  // namespace

ImageRGB draw_flight_picture(const std::vector<TelemetrySample>& tel, double v_max, double a_max, int width,
                             int height) {
  if (tel.empty() || width < 100 || height < 100) return {};
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const double t_end = std::max(1e-3, tel.back().t);
  const int margin = 40, gap = 30;
  const int panel_h = (height - 2 * margin - gap) / 2;
  draw_panel(img, cv::Rect(margin, margin, width - 2 * margin, panel_h), tel, true, v_max, t_end, "speed (m/s)");
  draw_panel(img, cv::Rect(margin, margin + panel_h + gap, width - 2 * margin, panel_h), tel, false, a_max, t_end,
             "acceleration (m/s^2)");
  char text[160];
  std::snprintf(text, sizeof text, "flight time %.1f s; thick: flown, thin: reference, dashed: limit", t_end);
  cv::putText(img, text, cv::Point(margin, height - 12), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 20, 20), 1,
              cv::LINE_AA);
  ImageRGB out(width, height, 0);
  std::memcpy(out.data.data(), img.data, out.data.size());
  return out;
}

}  // namespace qnav
