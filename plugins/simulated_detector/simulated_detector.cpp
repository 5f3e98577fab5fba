// detector "simulated" (oracle): the stand-in for the paper's open-vocabulary YOLOE, whose
// weights cannot be had here. It reads the simulator's instance masks through GroundTruth (for
// the current frame and for the goal image) and reports what a real detector would: boxes,
// masks, scores and the category names ("armchair", "bookcase", "lamp", ...), never an
// instance id. A noise model stands between truth and output:
//  - misses: p(detect) = recall · size(visible pixels) · visibility · range, where size is a
//    logistic in log pixels, visibility the visible share of the object's projected 3D box
//    (an occlusion proxy) and range falls linearly beyond range_full;
//  - label confusion to a related category (confusion_groups);
//  - box jitter proportional to the box size;
//  - false positives (Poisson per frame) with a random scene category on a random box.
// Every random draw comes from a generator reseeded per episode by Detector::reset. Because it
// reads ground truth, a config may use it only with `oracle: true`, and every results table
// marks the rows that do.
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/detector.hpp"

namespace {

struct NoiseOptions {
  double recall = 0.9;              // detection probability of a large, unoccluded, near object
  double size_half_pixels = 250.0;  // visible pixels at which the size term is 0.5
  double size_slope = 1.5;          // steepness of the size term in log pixels
  int min_pixels = 30;              // fewer visible pixels: never detected
  double occlusion_exponent = 0.5;  // visibility term = (visible share of the projected box)^this
  double range_full = 4.0;          // metres; beyond, the range term falls linearly ...
  double range_zero = 9.0;          // ... to 0 at this distance
  double confusion = 0.08;          // probability of reporting a related category
  double box_jitter = 0.05;         // std of each box edge, fraction of the box size
  double false_positives = 0.05;    // mean false detections per frame
  double score_noise = 0.08;        // std of the reported score
};

const std::vector<std::string>& default_groups() {
  // Related categories of the simulator's category table: the confusions a detector makes.
  static const std::vector<std::string> g = {
      "sofa,armchair,chair",         "table,desk,nightstand",   "cabinet,wardrobe,bookcase,nightstand",
      "lamp,pendant lamp",           "refrigerator,oven,washing machine,coffee machine",
      "sink,toilet,bathtub",         "tv,computer,printer",     "vase,plant,clock,aquarium"};
  return g;
}

class SimulatedDetector final : public qnav::Detector {
 public:
  static qnav::ParamList parameters() {
    using qnav::param;
    const NoiseOptions d;
    return {
        param<double>("recall", d.recall, "detection probability of a large, unoccluded, near object").range(0.0, 1.0),
        param<double>("size_half_pixels", d.size_half_pixels, "visible pixels at which the size term is 0.5")
            .range(1.0, 1e6),
        param<double>("size_slope", d.size_slope, "steepness of the size term in log pixels").range(0.01, 100),
        param<int>("min_pixels", d.min_pixels, "objects with fewer visible pixels are never detected").range(1, 1000000),
        param<double>("occlusion_exponent", d.occlusion_exponent,
                      "visibility term = (visible share of the projected 3D box)^this (0: no occlusion effect)")
            .range(0.0, 10),
        param<double>("range_full", d.range_full, "objects nearer than this are not harder to detect, m").range(0.0, 100),
        param<double>("range_zero", d.range_zero, "objects this far are never detected, m").range(0.1, 100),
        param<double>("confusion", d.confusion, "probability of reporting a related category").range(0.0, 1.0),
        param<std::vector<std::string>>("confusion_groups", default_groups(),
                                        "related categories, one comma-separated group per entry"),
        param<double>("box_jitter", d.box_jitter, "std of each box edge as a fraction of the box size").range(0.0, 1.0),
        param<double>("false_positives", d.false_positives, "mean false detections per frame (Poisson)")
            .range(0.0, 100),
        param<double>("score_noise", d.score_noise, "std of the reported score").range(0.0, 1.0),
    };
  }

  SimulatedDetector(const qnav::Params& p, const qnav::PluginContext& ctx)
      : truth_(ctx.ground_truth), camera_(ctx.settings->camera.model()) {
    if (!truth_)
      throw qnav::Error(ctx.key_path + ": the simulated detector reads instance masks and needs an environment with "
                        "ground truth (and `oracle: true`)");
    o_.recall = p.get_double("recall");
    o_.size_half_pixels = p.get_double("size_half_pixels");
    o_.size_slope = p.get_double("size_slope");
    o_.min_pixels = p.get_int("min_pixels");
    o_.occlusion_exponent = p.get_double("occlusion_exponent");
    o_.range_full = p.get_double("range_full");
    o_.range_zero = p.get_double("range_zero");
    o_.confusion = p.get_double("confusion");
    o_.box_jitter = p.get_double("box_jitter");
    o_.false_positives = p.get_double("false_positives");
    o_.score_noise = p.get_double("score_noise");
    if (o_.range_zero <= o_.range_full)
      throw qnav::ConfigError(ctx.key_path + ".range_zero: " + std::to_string(o_.range_zero) +
                              " must exceed range_full (" + std::to_string(o_.range_full) + ")");
    for (const auto& g : p.get<std::vector<std::string>>("confusion_groups")) {
      std::vector<std::string> members;
      std::stringstream ss(g);
      for (std::string m; std::getline(ss, m, ',');) {
        m.erase(0, m.find_first_not_of(' '));
        m.erase(m.find_last_not_of(' ') + 1);
        if (!m.empty()) members.push_back(m);
      }
      for (const auto& m : members)
        for (const auto& other : members)
          if (other != m) related_[m].push_back(other);
    }
  }

  void reset(std::uint64_t episode_seed) override { rng_.seed(episode_seed ^ 0xD1B54A32D192ED03ull); }

  std::vector<qnav::Detection> detect(const qnav::DetectorInput& in) override {
    const qnav::InstanceImage ids = in.goal_image ? truth_->goal_instance_image()
                                                  : (in.pose ? truth_->instance_image(*in.pose) : qnav::InstanceImage{});
    if (ids.empty()) throw qnav::Error("simulated detector: the environment rendered no instance image for this frame");
    if (ids.width != in.rgb->width || ids.height != in.rgb->height)
      throw qnav::Error("simulated detector: instance image " + std::to_string(ids.width) + "x" +
                        std::to_string(ids.height) + " does not match the RGB frame " + std::to_string(in.rgb->width) +
                        "x" + std::to_string(in.rgb->height));
    // Visible pixels and the 2D box of every instance in view, in id order (deterministic draws).
    struct Seen {
      int pixels = 0;
      int u0 = 1 << 30, v0 = 1 << 30, u1 = -1, v1 = -1;
    };
    std::map<int, Seen> seen;
    for (int v = 0; v < ids.height; ++v)
      for (int u = 0; u < ids.width; ++u) {
        const int id = *ids.at(u, v);
        if (id < 0) continue;
        Seen& s = seen[id];
        ++s.pixels;
        s.u0 = std::min(s.u0, u), s.v0 = std::min(s.v0, v), s.u1 = std::max(s.u1, u), s.v1 = std::max(s.v1, v);
      }
    std::vector<qnav::Detection> out;
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::normal_distribution<double> gauss(0.0, 1.0);
    for (const auto& [id, s] : seen) {
      const qnav::ObjectInstance* inst = truth_->instance(id);
      if (!inst || inst->category.empty() || s.pixels < o_.min_pixels) continue;
      const double p = detection_probability(*inst, s.pixels, in);
      // Draws happen for every candidate whatever the outcome, so one object's miss does not
      // shift the noise of the others.
      const double u_detect = uni(rng_), u_confuse = uni(rng_), u_pick = uni(rng_);
      const double j[4] = {gauss(rng_), gauss(rng_), gauss(rng_), gauss(rng_)};
      const double score_draw = gauss(rng_);
      if (u_detect >= p) continue;
      qnav::Detection d;
      const double w = s.u1 + 1 - s.u0, h = s.v1 + 1 - s.v0;
      d.x0 = clampf(s.u0 + j[0] * o_.box_jitter * w, 0, ids.width - 1);
      d.y0 = clampf(s.v0 + j[1] * o_.box_jitter * h, 0, ids.height - 1);
      d.x1 = clampf(s.u1 + 1 + j[2] * o_.box_jitter * w, d.x0 + 1, ids.width);
      d.y1 = clampf(s.v1 + 1 + j[3] * o_.box_jitter * h, d.y0 + 1, ids.height);
      d.label = inst->category;
      const auto rel = related_.find(inst->category);
      if (rel != related_.end() && !rel->second.empty() && u_confuse < o_.confusion)
        d.label = rel->second[std::min(rel->second.size() - 1, static_cast<size_t>(u_pick * rel->second.size()))];
      d.score = static_cast<float>(std::clamp(0.3 + 0.65 * p + o_.score_noise * score_draw, 0.05, 0.99));
      // The mask: the instance's visible pixels inside the reported box (YOLOE segments).
      d.mask = qnav::MaskImage(ids.width, ids.height, 0);
      for (int v = static_cast<int>(d.y0); v < static_cast<int>(std::ceil(d.y1)); ++v)
        for (int u = static_cast<int>(d.x0); u < static_cast<int>(std::ceil(d.x1)); ++u)
          if (*ids.at(u, v) == id) *d.mask.at(u, v) = 1;
      out.push_back(std::move(d));
    }
    add_false_positives(ids, seen, out);
    return out;
  }

 private:
  static float clampf(double x, double lo, double hi) { return static_cast<float>(std::clamp(x, lo, hi)); }

  double detection_probability(const qnav::ObjectInstance& inst, int pixels, const qnav::DetectorInput& in) const {
    const double size = 1.0 / (1.0 + std::exp(-o_.size_slope * (std::log(pixels) - std::log(o_.size_half_pixels))));
    double visibility = 1.0, range = 1.0;
    if (in.pose) {
      const double area = projected_area(inst.box, *in.pose);
      if (area > 0 && o_.occlusion_exponent > 0)
        visibility = std::pow(std::min(1.0, pixels / area), o_.occlusion_exponent);
      const double d = std::sqrt(inst.box.squaredExteriorDistance(in.pose->position));
      if (d > o_.range_full) range = std::max(0.0, 1.0 - (d - o_.range_full) / (o_.range_zero - o_.range_full));
    }
    return o_.recall * size * visibility * range;
  }

  // Pixels covered by the 3D box's projection, clipped to the image (0 when a corner is behind
  // the camera: no occlusion estimate then).
  double projected_area(const Eigen::AlignedBox3d& box, const qnav::Pose& pose) const {
    const Eigen::Matrix3d Rt = pose.orientation.toRotationMatrix().transpose();
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d b = Rt * (box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)) - pose.position);
      if (b.x() < 0.05) return 0.0;
      const double u = camera_.cx - camera_.fx * b.y() / b.x(), v = camera_.cy - camera_.fy * b.z() / b.x();
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    u0 = std::max(u0, 0.0), v0 = std::max(v0, 0.0);
    u1 = std::min(u1, static_cast<double>(camera_.width)), v1 = std::min(v1, static_cast<double>(camera_.height));
    return (u1 > u0 && v1 > v0) ? (u1 - u0) * (v1 - v0) : 0.0;
  }

  template <class SeenMap>
  void add_false_positives(const qnav::InstanceImage& ids, const SeenMap& seen, std::vector<qnav::Detection>& out) {
    if (o_.false_positives <= 0) return;
    std::poisson_distribution<int> count(o_.false_positives);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    const int n = count(rng_);
    // Labels come from the scene's categories (a detector hallucinates plausible classes).
    std::vector<std::string> labels;
    {
      std::set<std::string> cats;
      for (const auto& i : truth_->instances())
        if (!i.category.empty()) cats.insert(i.category);
      labels.assign(cats.begin(), cats.end());
    }
    (void)seen;
    for (int k = 0; k < n && !labels.empty(); ++k) {
      const double w = 20 + uni(rng_) * 60, h = 20 + uni(rng_) * 60;
      qnav::Detection d;
      d.x0 = static_cast<float>(uni(rng_) * (ids.width - w));
      d.y0 = static_cast<float>(uni(rng_) * (ids.height - h));
      d.x1 = static_cast<float>(d.x0 + w);
      d.y1 = static_cast<float>(d.y0 + h);
      d.label = labels[std::min(labels.size() - 1, static_cast<size_t>(uni(rng_) * labels.size()))];
      d.score = static_cast<float>(0.25 + 0.25 * uni(rng_));
      out.push_back(std::move(d));
    }
  }

  const qnav::GroundTruth* truth_;
  qnav::CameraModel camera_;
  NoiseOptions o_;
  std::map<std::string, std::vector<std::string>> related_;
  std::mt19937_64 rng_{0};
};

}  // namespace

QNAV_REGISTER_ORACLE_PLUGIN(qnav::Detector, SimulatedDetector, "simulated",
                            "oracle: open-vocabulary detections from the simulator's instance masks with a noise model")
