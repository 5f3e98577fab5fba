#include "qnav/evaluation/perception_matching.hpp"

#include <algorithm>
#include <numeric>

#include "qnav/error.hpp"
#include "qnav/ground_truth.hpp"

namespace qnav {

const char* to_string(LabelVocabulary v) { return v == LabelVocabulary::open ? "open" : "coco80"; }

LabelVocabulary label_vocabulary_from_string(const std::string& name) {
  if (name == "open") return LabelVocabulary::open;
  if (name == "coco80") return LabelVocabulary::coco80;
  throw Error("label vocabulary '" + name + "': expected open or coco80");
}

const std::map<std::string, std::vector<std::string>>& coco_category_table() {
  // COCO's furniture, appliance and indoor classes against the simulator's category table
  // (plugins/simulator/src/category_table.cpp). Where the simulator folds several kinds into
  // one category the COCO class follows it: its "chair" holds benches and stools, its "coffee
  // machine" toasters, its "vase" bowls, its "oven" microwave ovens. COCO's "chair" covers
  // armchairs and its "dining table" any table or desk. Simulator categories no class names
  // (rug, lamp, pendant lamp, nightstand, bookcase, wardrobe, cabinet, washing machine,
  // bathtub, piano, radiator, aquarium, printer) are "not in vocabulary" for COCO-80.
  static const std::map<std::string, std::vector<std::string>> table = {
      {"couch", {"sofa"}},
      {"chair", {"chair", "armchair"}},
      {"bench", {"chair"}},
      {"potted plant", {"plant"}},
      {"dining table", {"table", "desk"}},
      {"bed", {"bed"}},
      {"toilet", {"toilet"}},
      {"sink", {"sink"}},
      {"tv", {"tv"}},
      {"laptop", {"computer"}},
      {"keyboard", {"computer"}},
      {"refrigerator", {"refrigerator"}},
      {"oven", {"oven"}},
      {"microwave", {"oven"}},
      {"toaster", {"coffee machine"}},
      {"clock", {"clock"}},
      {"vase", {"vase"}},
      {"bowl", {"vase"}},
  };
  return table;
}

std::vector<std::string> label_categories(const std::string& label, LabelVocabulary vocabulary) {
  if (vocabulary == LabelVocabulary::open) return {label};
  const auto& table = coco_category_table();
  const auto it = table.find(label);
  return it == table.end() ? std::vector<std::string>{} : it->second;
}

bool in_vocabulary(const std::string& category, LabelVocabulary vocabulary) {
  if (vocabulary == LabelVocabulary::open) return true;
  for (const auto& [label, categories] : coco_category_table())
    if (std::find(categories.begin(), categories.end(), category) != categories.end()) return true;
  return false;
}

std::vector<VisibleInstance> visible_instances(const InstanceImage& ids, const GroundTruth& truth) {
  std::map<int, VisibleInstance> seen;
  for (int v = 0; v < ids.height; ++v)
    for (int u = 0; u < ids.width; ++u) {
      const int id = *ids.at(u, v);
      if (id < 0) continue;
      auto [it, added] = seen.try_emplace(id);
      VisibleInstance& s = it->second;
      if (added) {
        s.id = id;
        s.x0 = static_cast<float>(u), s.y0 = static_cast<float>(v);
        s.x1 = static_cast<float>(u + 1), s.y1 = static_cast<float>(v + 1);
      }
      ++s.pixels;
      s.x0 = std::min(s.x0, static_cast<float>(u)), s.y0 = std::min(s.y0, static_cast<float>(v));
      s.x1 = std::max(s.x1, static_cast<float>(u + 1)), s.y1 = std::max(s.y1, static_cast<float>(v + 1));
    }
  std::vector<VisibleInstance> out;
  for (auto& [id, s] : seen) {
    const ObjectInstance* inst = truth.instance(id);
    if (!inst || inst->category.empty()) continue;
    s.category = inst->category;
    out.push_back(std::move(s));
  }
  return out;
}

double box_iou(float ax0, float ay0, float ax1, float ay1, float bx0, float by0, float bx1, float by1) {
  const double iw = std::max(0.0f, std::min(ax1, bx1) - std::max(ax0, bx0));
  const double ih = std::max(0.0f, std::min(ay1, by1) - std::max(ay0, by0));
  const double inter = iw * ih;
  const double a = std::max(0.0f, ax1 - ax0) * static_cast<double>(std::max(0.0f, ay1 - ay0));
  const double b = std::max(0.0f, bx1 - bx0) * static_cast<double>(std::max(0.0f, by1 - by0));
  const double uni = a + b - inter;
  return uni > 0 ? inter / uni : 0.0;
}

void tally_frame(const std::vector<Detection>& detections, const std::vector<VisibleInstance>& instances,
                 LabelVocabulary vocabulary, const MatchOptions& options, PerceptionTally& tally) {
  ++tally.frames;
  auto counts = [&](const std::string& key, bool in_vocabulary_key) -> PerceptionCounts& {
    tally.category_in_vocabulary.emplace(key, in_vocabulary_key);
    return tally.categories[key];
  };
  std::vector<bool> present(instances.size()), found(instances.size(), false);
  for (size_t i = 0; i < instances.size(); ++i) {
    present[i] = instances[i].pixels >= options.min_pixels;
    if (!present[i]) continue;
    const bool known = in_vocabulary(instances[i].category, vocabulary);
    ++counts(instances[i].category, known).present;
    if (known) ++tally.overall.present;
  }
  // Highest score first (ties: input order), as a detector's ranked output is judged.
  std::vector<size_t> order(detections.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return detections[a].score > detections[b].score; });
  for (size_t k : order) {
    const Detection& d = detections[k];
    const std::vector<std::string> cats = label_categories(d.label, vocabulary);
    int best = -1;
    double best_iou = 0;
    bool ignored = false;
    for (size_t i = 0; i < instances.size(); ++i) {
      const VisibleInstance& in = instances[i];
      if (std::find(cats.begin(), cats.end(), in.category) == cats.end()) continue;
      const double iou = box_iou(d.x0, d.y0, d.x1, d.y1, in.x0, in.y0, in.x1, in.y1);
      if (iou < options.min_iou) continue;
      if (!present[i]) {
        ignored = true;
      } else if (!found[i] && iou > best_iou) {
        best = static_cast<int>(i), best_iou = iou;
      }
    }
    if (best >= 0) {
      found[best] = true;
      PerceptionCounts& c = counts(instances[best].category, true);
      ++c.found, ++c.detections, ++c.correct;
      ++tally.overall.found, ++tally.overall.detections, ++tally.overall.correct;
    } else if (ignored) {
      ++tally.ignored_detections;
    } else {
      PerceptionCounts& c = cats.empty() ? counts(d.label + " (no category)", true) : counts(cats.front(), true);
      ++c.detections;
      ++tally.overall.detections;
    }
  }
}

}  // namespace qnav
