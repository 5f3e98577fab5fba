// Yaw profile along a trajectory (Sec. V.B of "Flying to Image-Specified Objects: 3D Quadrotor
// Navigation via Cross-Graph Memory and Viewpoint Planning"; FUEL plans yaw alongside position).
// A constant rate spread over the whole duration rather than turning at full rate first: the
// camera sweeps smoothly and the rate is as low as the duration allows.
#include "qnav/trajectory/yaw_profile.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "qnav/error.hpp"

namespace qnav {

namespace {
constexpr double kPi = 3.14159265358979323846;

// The arguments both profiles share; `who` names the function in the error.
void check_yaw_arguments(const char* who, double current_yaw, double target_yaw, double duration, double max_yaw_rate,
                         double interval) {
  auto fail = [who](const char* what, double v) {
    std::ostringstream os;
    os << who << ": " << what << ", got " << v;
    throw Error(os.str());
  };
  if (!std::isfinite(current_yaw)) fail("current_yaw must be finite", current_yaw);
  if (!std::isfinite(target_yaw)) fail("target_yaw must be finite", target_yaw);
  if (!(duration >= 0.0) || !std::isfinite(duration)) fail("duration must be finite and >= 0", duration);
  if (!(max_yaw_rate > 0.0) || !std::isfinite(max_yaw_rate)) fail("max_yaw_rate must be finite and > 0", max_yaw_rate);
  if (!(interval > 0.0) || !std::isfinite(interval)) fail("interval must be finite and > 0", interval);
}
}  // namespace

double wrap_angle(double a) {
  const double two_pi = 2.0 * kPi;
  double w = std::fmod(a, two_pi);  // (-2 pi, 2 pi)
  if (w > kPi) w -= two_pi;
  else if (w <= -kPi) w += two_pi;
  return w;
}

double YawProfile::at(double t) const {
  if (yaw.empty()) throw Error("YawProfile::at: empty profile");
  if (yaw.size() == 1 || !(interval > 0.0)) return yaw.front();
  const double u = std::clamp(t, 0.0, duration()) / interval;
  const size_t k = std::min(static_cast<size_t>(u), yaw.size() - 2);
  const double s = u - static_cast<double>(k);
  return wrap_angle(yaw[k] + s * wrap_angle(yaw[k + 1] - yaw[k]));
}

YawProfile plan_yaw(double current_yaw, double target_yaw, double duration, double max_yaw_rate, double interval) {
  check_yaw_arguments("plan_yaw", current_yaw, target_yaw, duration, max_yaw_rate, interval);

  const double turn = wrap_angle(target_yaw - current_yaw);
  const double T = std::max(duration, std::abs(turn) / max_yaw_rate);
  YawProfile out;
  const int steps = static_cast<int>(std::ceil(T / interval - 1e-9));
  if (steps <= 0) {
    out.interval = interval;
    out.yaw = {wrap_angle(current_yaw)};
    if (turn != 0.0) out.yaw.push_back(wrap_angle(target_yaw));  // turn below rounding: one step
    return out;
  }
  out.interval = T / steps;
  out.yaw.resize(static_cast<size_t>(steps) + 1);
  for (int k = 0; k <= steps; ++k) out.yaw[static_cast<size_t>(k)] = wrap_angle(current_yaw + turn * (double(k) / steps));
  out.yaw.back() = wrap_angle(current_yaw + turn);
  return out;
}

YawProfile plan_yaw_along(double current_yaw, double target_yaw, double duration,
                          const std::function<Eigen::Vector3d(double t)>& position, double max_yaw_rate,
                          double interval, double min_speed, double lookahead) {
  check_yaw_arguments("plan_yaw_along", current_yaw, target_yaw, duration, max_yaw_rate, interval);
  if (!(min_speed >= 0.0) || !std::isfinite(min_speed))
    throw Error("plan_yaw_along: min_speed must be finite and >= 0, got " + std::to_string(min_speed));
  if (!(lookahead > 0.0) || !std::isfinite(lookahead))
    throw Error("plan_yaw_along: lookahead must be finite and > 0, got " + std::to_string(lookahead));

  YawProfile out;
  // Samples end exactly at `duration`, as plan_yaw's do; the hover after it keeps the interval.
  const int steps = std::max(1, static_cast<int>(std::ceil(duration / interval - 1e-9)));
  out.interval = duration > 0 ? duration / steps : interval;
  const double step = max_yaw_rate * out.interval;
  double yaw = wrap_angle(current_yaw);
  out.yaw.push_back(yaw);
  auto toward = [&](double desired) {
    yaw = wrap_angle(yaw + std::clamp(wrap_angle(desired - yaw), -step, step));
    out.yaw.push_back(yaw);
  };
  for (int k = 1; k <= steps && duration > 0; ++k) {
    const double t = out.interval * k;
    const Eigen::Vector3d ahead = position(std::min(duration, t + lookahead)) - position(t);
    const double run = std::hypot(ahead.x(), ahead.y());
    // The turn to the target must still fit: begin it when the time left is what it needs.
    const double left = duration - t;
    const bool along = std::isfinite(run) && run >= min_speed * lookahead && run > 1e-6 &&
                       std::abs(wrap_angle(target_yaw - yaw)) / max_yaw_rate < left - out.interval;
    toward(along ? std::atan2(ahead.y(), ahead.x()) : target_yaw);
  }
  // Hover at the end until the camera faces target_yaw.
  for (int guard = 0; std::abs(wrap_angle(target_yaw - yaw)) > 1e-9 && guard < 100000; ++guard) toward(target_yaw);
  out.yaw.back() = wrap_angle(target_yaw);
  return out;
}

}  // namespace qnav
