#include "qnav/evaluation/perception_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "qnav/error.hpp"
#include "qnav/evaluation/evaluator.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/memory/perception.hpp"
#include "qnav/navigation/navigator.hpp"
#include "qnav/pipeline.hpp"
#include "qnav/progress.hpp"

namespace qnav {

namespace {

// One frame as the report keeps it until the vocabulary is known: boxes and labels only.
struct KeptFrame {
  std::vector<Detection> detections;
  std::vector<VisibleInstance> instances;
};

}  // namespace

std::vector<Pose> perception_views(const Episode& episode, const GroundTruth& truth, const PerceptionViewOptions& o,
                                   int* skipped) {
  std::vector<Pose> out;
  int missed = 0;
  const ObjectInstance* goal = truth.instance(episode.goal_object_id);
  if (!goal) throw Error("episode " + episode.episode_id + ": no instance " + std::to_string(episode.goal_object_id));
  const Eigen::Vector3d centre = goal->box.center();
  std::mt19937_64 rng(episode_seed(o.seed, episode.episode_id));
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const int near_goal = (o.frames + 1) / 2, on_line = o.frames / 2;
  // Near the goal: a position at flying height between goal_min_distance and goal_max_distance
  // of the goal's box, free, from which the goal instance appears (the views a success ends on).
  const double reach = 0.5 * goal->box.sizes().head<2>().norm() + o.goal_max_distance;
  for (int k = 0; k < near_goal; ++k) {
    bool placed = false;
    for (int t = 0; t < o.tries && !placed; ++t) {
      const double angle = 2 * M_PI * uni(rng), r = reach * std::sqrt(uni(rng));
      const Eigen::Vector3d p(centre.x() + r * std::cos(angle), centre.y() + r * std::sin(angle), o.flying_height);
      const double d = truth.distance_to_instance(goal->id, p);
      if (d < o.goal_min_distance || d > o.goal_max_distance || truth.clearance(p) < o.min_clearance) continue;
      const Pose pose = Pose::from_position_yaw(p, std::atan2(centre.y() - p.y(), centre.x() - p.x()));
      if (truth.visible_pixels(goal->id, pose) < truth.min_visible_pixels()) continue;
      out.push_back(pose);
      placed = true;
    }
    missed += placed ? 0 : 1;
  }
  // Along the straight line start -> goal: evenly spaced, each nudged (up to 0.5 m) until free,
  // looking towards the goal as a searching flight would.
  const Eigen::Vector2d a = episode.start.position.head<2>(), b = centre.head<2>();
  const double yaw = (b - a).norm() > 1e-6 ? std::atan2(b.y() - a.y(), b.x() - a.x()) : episode.start.yaw();
  for (int k = 0; k < on_line; ++k) {
    const double s = static_cast<double>(k + 1) / (on_line + 1);
    const Eigen::Vector2d q = a + s * (b - a);
    bool placed = false;
    for (int t = 0; t < o.tries && !placed; ++t) {
      const double nudge = t == 0 ? 0.0 : 0.5 * std::sqrt(uni(rng)), angle = 2 * M_PI * uni(rng);
      const Eigen::Vector3d p(q.x() + nudge * std::cos(angle), q.y() + nudge * std::sin(angle), o.flying_height);
      if (truth.clearance(p) < o.min_clearance) continue;
      out.push_back(Pose::from_position_yaw(p, yaw));
      placed = true;
    }
    missed += placed ? 0 : 1;
  }
  if (skipped) *skipped = missed;
  return out;
}

const char* to_string(GoalOutcome o) {
  switch (o) {
    case GoalOutcome::correct: return "correct";
    case GoalOutcome::wrong_label: return "wrong_label";
    case GoalOutcome::other_detected: return "other_object_goal_detected";
    case GoalOutcome::other_missed: return "other_object_goal_missed";
    case GoalOutcome::none: return "none";
  }
  return "?";
}

int PerceptionReport::goal_count(GoalOutcome o) const {
  return static_cast<int>(std::count_if(goals.begin(), goals.end(), [&](const auto& g) { return g.outcome == o; }));
}

GoalDescriptionRecord judge_goal_description(const std::string& episode_id, int goal_id, const std::string& category,
                                             const InstanceImage& ids, const GoalDescription& goal,
                                             const std::vector<Detection>& kept, LabelVocabulary vocabulary,
                                             double min_iou) {
  GoalDescriptionRecord r;
  r.episode_id = episode_id;
  r.category = category;
  r.detections = static_cast<int>(kept.size());
  float* g = r.goal_box;
  bool any = false;
  for (int v = 0; v < ids.height; ++v)
    for (int u = 0; u < ids.width; ++u)
      if (*ids.at(u, v) == goal_id) {
        const float fu = static_cast<float>(u), fv = static_cast<float>(v);
        if (!any) g[0] = fu, g[1] = fv, g[2] = fu + 1, g[3] = fv + 1, any = true;
        g[0] = std::min(g[0], fu), g[1] = std::min(g[1], fv), g[2] = std::max(g[2], fu + 1), g[3] = std::max(g[3], fv + 1);
      }
  auto iou = [&](const Detection& d) { return any ? box_iou(d.x0, d.y0, d.x1, d.y1, g[0], g[1], g[2], g[3]) : 0.0; };
  if (!goal.has_object) return r;  // GoalOutcome::none
  const Detection& c = goal.object;
  r.label = c.label;
  r.iou = iou(c);
  r.chosen_box[0] = c.x0, r.chosen_box[1] = c.y0, r.chosen_box[2] = c.x1, r.chosen_box[3] = c.y1;
  if (r.iou >= min_iou) {
    const auto cats = label_categories(c.label, vocabulary);
    r.outcome = std::find(cats.begin(), cats.end(), category) != cats.end() ? GoalOutcome::correct
                                                                            : GoalOutcome::wrong_label;
  } else {
    const bool detected = std::any_of(kept.begin(), kept.end(), [&](const Detection& d) { return iou(d) >= min_iou; });
    r.outcome = detected ? GoalOutcome::other_detected : GoalOutcome::other_missed;
  }
  return r;
}

PerceptionReport run_perception_report(Pipeline& p, const Dataset& dataset, const std::string& name,
                                       const PerceptionReportOptions& opt) {
  if (!p.environment) throw ConfigError("pipeline.environment: the perception report needs an environment");
  if (!p.detector)
    throw ConfigError("pipeline.detector: the perception report measures a detector; none is configured");
  PerceptionReport report;
  report.name = name;
  report.oracles = oracle_stages(p.entries);
  for (const auto& e : p.entries)
    if (e.key_path == "pipeline.detector" && e.info) {
      report.detector = e.info->type;
      report.detector_is_oracle = e.info->oracle;
    }
  report.min_score = p.settings.memory.min_detection_score;

  std::vector<const Episode*> episodes;
  for (const auto& e : dataset.episodes) episodes.push_back(&e);
  if (opt.max_episodes > 0 && static_cast<int>(episodes.size()) > opt.max_episodes) episodes.resize(opt.max_episodes);
  report.episodes = static_cast<int>(episodes.size());
  Progress progress("perception " + name, report.episodes, stderr);

  std::vector<KeptFrame> frames;
  struct PendingGoal {
    std::string episode_id;
    int goal_id;
    std::string category;
    InstanceImage ids;
    GoalDescription goal;
    std::vector<Detection> kept;
  };
  std::vector<PendingGoal> pending_goals;  // judged once the vocabulary is known
  bool class_ids = false;
  MatchOptions match = opt.match;
  for (const Episode* ep : episodes) {
    const Observation start = p.environment->reset(*ep);
    const GroundTruth* truth = p.environment->ground_truth();
    if (!truth) throw Error("environment '" + p.environment->dataset_name() + "' has no ground truth to compare with");
    match.min_pixels = truth->min_visible_pixels();
    const std::uint64_t seed = episode_seed(static_cast<std::uint64_t>(p.settings.seed), ep->episode_id);
    {
      // The goal description exactly as the episode makes it: same detector seed, same rule.
      const ImageRGB goal_image = p.environment->goal_image(*ep, opt.dataset_dir);
      std::vector<Detection> kept;
      GoalDescription goal = describe_goal(p, goal_image, seed, &kept);
      const ObjectInstance* inst = truth->instance(ep->goal_object_id);
      if (!inst) throw Error("episode " + ep->episode_id + ": no instance " + std::to_string(ep->goal_object_id));
      // Boxes and labels are all the judgement reads: masks and embeddings are not kept.
      for (Detection& d : kept) class_ids = class_ids || d.label_id >= 0, d.mask = MaskImage();
      GoalDescription boxed;
      boxed.has_object = goal.has_object;
      boxed.object = std::move(goal.object);
      boxed.object.mask = MaskImage();
      pending_goals.push_back({ep->episode_id, ep->goal_object_id, inst->category, truth->goal_instance_image(),
                               std::move(boxed), std::move(kept)});
    }
    p.detector->reset(seed);  // the views draw as before the goal descriptions were added
    int skipped = 0;
    std::vector<Observation> views{start};
    for (const Pose& pose : perception_views(*ep, *truth, opt.views, &skipped))
      views.push_back(p.environment->observe_at(pose));
    report.skipped_views += skipped;
    for (const Observation& obs : views) {
      const InstanceImage ids = truth->instance_image(obs.pose);
      if (ids.empty()) throw Error("environment '" + p.environment->dataset_name() + "' rendered no instance image");
      DetectorInput in;
      in.rgb = &obs.rgb;
      in.depth = &obs.depth;
      in.pose = &obs.pose;
      KeptFrame f;
      for (Detection& d : p.detector->detect(in)) {
        if (d.score < report.min_score) continue;  // never reaches the memory graph
        class_ids = class_ids || d.label_id >= 0;
        d.mask = MaskImage();
        f.detections.push_back(std::move(d));
      }
      f.instances = visible_instances(ids, *truth);
      frames.push_back(std::move(f));
    }
    if (opt.progress) progress.tick(ep->episode_id);
  }
  if (opt.progress) progress.finish();
  report.vocabulary = opt.vocabulary == "auto" ? (class_ids ? LabelVocabulary::coco80 : LabelVocabulary::open)
                                               : label_vocabulary_from_string(opt.vocabulary);
  for (const KeptFrame& f : frames) tally_frame(f.detections, f.instances, report.vocabulary, match, report.tally);
  report.goal_iou = match.min_iou;
  for (const PendingGoal& g : pending_goals)
    report.goals.push_back(judge_goal_description(g.episode_id, g.goal_id, g.category, g.ids, g.goal, g.kept,
                                                  report.vocabulary, match.min_iou));
  report.frames = report.tally.frames;
  return report;
}

namespace {
std::string number(double v, int digits = 2) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
}  // namespace

std::string perception_markdown(const std::vector<PerceptionReport>& reports) {
  std::ostringstream os;
  os << "# qnav perception\n\n"
        "Detections against the simulator's instance masks at the same poses. An instance is present\n"
        "with at least the ground truth's min_visible_pixels visible pixels; a detection matches it when\n"
        "the IoU of the boxes is at least 0.5 and its label stands for the instance's category.\n"
        "Overall: micro-averaged over every frame (recall over in-vocabulary instances only).\n";
  for (const auto& r : reports) {
    os << "\n## " << r.name << "\n\n"
       << "detector `" << r.detector << "`" << (r.detector_is_oracle ? " (**ORACLE**: reads the instance masks)" : "")
       << ", vocabulary " << to_string(r.vocabulary) << ", detections with score >= " << number(r.min_score) << "; "
       << r.episodes << " episodes, " << r.frames << " frames";
    if (r.skipped_views) os << " (" << r.skipped_views << " views found no free position)";
    os << ", " << r.tally.ignored_detections << " detections of instances below the pixel threshold ignored.\n";
    if (!r.oracles.empty()) os << "\n**" << oracle_line(r.oracles) << ".**\n";
    os << "\n| category | present | found | recall | detections | correct | precision |\n"
          "|---|---|---|---|---|---|---|\n";
    for (const auto& [category, c] : r.tally.categories) {
      const bool known = r.tally.category_in_vocabulary.at(category);
      os << "| " << category << " | " << c.present << " | " << (known ? std::to_string(c.found) : "-") << " | "
         << (!known      ? "not in vocabulary"
             : c.present ? number(c.recall())
                         : "-")
         << " | " << c.detections << " | " << c.correct << " | " << (c.detections ? number(c.precision()) : "-")
         << " |\n";
    }
    const PerceptionCounts& o = r.tally.overall;
    os << "| **overall** | " << o.present << " | " << o.found << " | **" << number(o.recall()) << "** | "
       << o.detections << " | " << o.correct << " | **" << number(o.precision()) << "** |\n";
    if (r.goals.empty()) continue;
    const double n = static_cast<double>(r.goals.size());
    auto share = [&](GoalOutcome g) {
      return std::to_string(r.goal_count(g)) + " (" + number(r.goal_count(g) / n) + ")";
    };
    os << "\n### The goal object of I_g\n\n"
          "The goal image through the same detector and the goal-object rule, seeded as in the episode, against\n"
          "the goal's visible pixels in I_g (box IoU >= "
       << number(r.goal_iou) << ").\n\n"
       << "| episodes | correct | goal's box, wrong label | another object, goal detected | another object, goal "
          "missed | none |\n|---|---|---|---|---|---|\n"
       << "| " << r.goals.size() << " | **" << share(GoalOutcome::correct) << "** | " << share(GoalOutcome::wrong_label)
       << " | " << share(GoalOutcome::other_detected) << " | " << share(GoalOutcome::other_missed) << " | "
       << share(GoalOutcome::none) << " |\n";
    bool header = false;
    for (const GoalDescriptionRecord& g : r.goals) {
      if (g.outcome == GoalOutcome::correct) continue;
      if (!header) os << "\n| episode | goal | outcome | chosen label | IoU | detections |\n|---|---|---|---|---|---|\n";
      header = true;
      os << "| " << g.episode_id << " | " << g.category << " | " << to_string(g.outcome) << " | "
         << (g.label.empty() ? "-" : g.label) << " | " << number(g.iou) << " | " << g.detections << " |\n";
    }
  }
  return os.str();
}

std::string goal_descriptions_csv(const std::vector<PerceptionReport>& reports) {
  std::ostringstream os;
  os << "config,episode,category,outcome,label,iou,detections,goal_x0,goal_y0,goal_x1,goal_y1,chosen_x0,chosen_y0,"
        "chosen_x1,chosen_y1\n";
  for (const auto& r : reports)
    for (const GoalDescriptionRecord& g : r.goals) {
      os << r.name << "," << g.episode_id << "," << g.category << "," << to_string(g.outcome) << "," << g.label << ","
         << number(g.iou, 4) << "," << g.detections;
      for (float v : g.goal_box) os << "," << number(v, 1);
      for (float v : g.chosen_box) os << "," << number(v, 1);
      os << "\n";
    }
  return os.str();
}

std::string perception_csv(const std::vector<PerceptionReport>& reports) {
  std::ostringstream os;
  os << "config,detector,oracle,category,in_vocabulary,present,found,recall,detections,correct,precision\n";
  auto row = [&](const PerceptionReport& r, const std::string& category, bool known, const PerceptionCounts& c) {
    const std::string quoted = category.find(',') != std::string::npos ? "\"" + category + "\"" : category;
    os << r.name << "," << r.detector << "," << (r.detector_is_oracle ? 1 : 0) << "," << quoted << ","
       << (known ? 1 : 0) << "," << c.present << "," << c.found << "," << number(c.recall(), 4) << "," << c.detections
       << "," << c.correct << "," << number(c.precision(), 4) << "\n";
  };
  for (const auto& r : reports) {
    for (const auto& [category, c] : r.tally.categories)
      row(r, category, r.tally.category_in_vocabulary.at(category), c);
    row(r, "overall", true, r.tally.overall);
  }
  return os.str();
}

}  // namespace qnav
