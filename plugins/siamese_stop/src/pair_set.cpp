#include "qnav/siamese_stop/pair_set.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>

#include "qnav/error.hpp"

namespace qnav::siamese {

int PairSet::add_goal(const std::vector<float>& g_obs, const std::vector<float>& g_obj) {
  goal_observation.push_back(g_obs);
  goal_object.push_back(g_obj);
  return static_cast<int>(goal_observation.size()) - 1;
}

void PairSet::add_view(int goal, const std::string& scene, const std::string& kind, bool label,
                       const FrameFeatures& f, const std::vector<bool>& candidate_labels) {
  // A view without candidates tells no object size (I_g may show no object either).
  if (views.empty()) sizes.observation = f.sizes.observation, sizes.matcher = f.sizes.matcher;
  if (sizes.object == 0) sizes.object = f.sizes.object;
  const bool fits = f.sizes.observation == sizes.observation && f.sizes.matcher == sizes.matcher &&
                    (f.sizes.object == sizes.object || (f.sizes.object == 0 && f.candidates.empty()));
  if (!fits)
    throw Error("pair set: a view with observation/object sizes " + std::to_string(f.sizes.observation) + "/" +
                std::to_string(f.sizes.object) + " joins a set of " + std::to_string(sizes.observation) + "/" +
                std::to_string(sizes.object));
  if (candidate_labels.size() != f.candidates.size())
    throw Error("pair set: " + std::to_string(candidate_labels.size()) + " labels for " +
                std::to_string(f.candidates.size()) + " candidates");
  View v;
  v.goal = goal;
  v.scene = scene;
  v.kind = kind;
  v.label = label;
  v.first_candidate = static_cast<int>(candidates.size());
  v.candidate_count = static_cast<int>(f.candidates.size());
  const int id = static_cast<int>(views.size());
  views.push_back(v);
  observation.push_back(f.observation);
  for (size_t i = 0; i < f.candidates.size(); ++i)
    candidates.push_back({id, static_cast<bool>(candidate_labels[i]), f.candidates[i].object, f.candidates[i].scalars});
}

namespace {

constexpr char kMagic[8] = {'q', 'n', 'a', 'v', 'p', 'a', 'i', 'r'};
constexpr std::int32_t kVersion = 2;  // 2: the scalars hold the memory cues

struct Writer {
  std::ofstream& out;
  void i32(std::int32_t v) { out.write(reinterpret_cast<const char*>(&v), sizeof v); }
  void str(const std::string& s) {
    i32(static_cast<std::int32_t>(s.size()));
    out.write(s.data(), static_cast<std::streamsize>(s.size()));
  }
  void vec(const std::vector<float>& v) {
    i32(static_cast<std::int32_t>(v.size()));
    out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(float)));
  }
};

struct Reader {
  std::ifstream& in;
  const std::filesystem::path& file;
  std::int32_t i32() {
    std::int32_t v = 0;
    in.read(reinterpret_cast<char*>(&v), sizeof v);
    if (!in || v < 0) throw Error(file.string() + ": truncated or corrupt pair cache");
    return v;
  }
  std::string str() {
    std::string s(static_cast<size_t>(i32()), '\0');
    in.read(s.data(), static_cast<std::streamsize>(s.size()));
    return s;
  }
  std::vector<float> vec() {
    std::vector<float> v(static_cast<size_t>(i32()));
    in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(float)));
    if (!in) throw Error(file.string() + ": truncated pair cache");
    return v;
  }
};

}  // namespace

void PairSet::write(const std::filesystem::path& file) const {
  // Written beside and renamed, so a kill mid-write never leaves a half cache behind.
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw Error(tmp.string() + ": cannot write");
    out.write(kMagic, sizeof kMagic);
    Writer w{out};
    w.i32(kVersion);
    w.i32(sizes.observation);
    w.i32(sizes.object);
    w.i32(sizes.matcher ? 1 : 0);
    w.i32(static_cast<std::int32_t>(goal_observation.size()));
    for (size_t g = 0; g < goal_observation.size(); ++g) w.vec(goal_observation[g]), w.vec(goal_object[g]);
    w.i32(static_cast<std::int32_t>(views.size()));
    for (size_t i = 0; i < views.size(); ++i) {
      const View& v = views[i];
      w.i32(v.goal), w.str(v.scene), w.str(v.kind), w.i32(v.label ? 1 : 0), w.i32(v.first_candidate),
          w.i32(v.candidate_count), w.vec(observation[i]);
    }
    w.i32(static_cast<std::int32_t>(candidates.size()));
    for (const auto& c : candidates) w.i32(c.view), w.i32(c.label ? 1 : 0), w.vec(c.object), w.vec(c.scalars);
    if (!out) throw Error(tmp.string() + ": write failed");
  }
  std::filesystem::rename(tmp, file);
}

PairSet PairSet::read(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot open the pair cache");
  char magic[sizeof kMagic] = {};
  in.read(magic, sizeof magic);
  if (!in || std::memcmp(magic, kMagic, sizeof kMagic) != 0) throw Error(file.string() + ": not a qnav pair cache");
  Reader r{in, file};
  if (r.i32() != kVersion) throw Error(file.string() + ": pair cache of another version; delete it to resample");
  PairSet s;
  s.sizes.observation = r.i32();
  s.sizes.object = r.i32();
  s.sizes.matcher = r.i32() != 0;
  const int goals = r.i32();
  for (int g = 0; g < goals; ++g) {
    s.goal_observation.push_back(r.vec());
    s.goal_object.push_back(r.vec());
  }
  const int views = r.i32();
  for (int i = 0; i < views; ++i) {
    View v;
    v.goal = r.i32();
    v.scene = r.str();
    v.kind = r.str();
    v.label = r.i32() != 0;
    v.first_candidate = r.i32();
    v.candidate_count = r.i32();
    s.views.push_back(v);
    s.observation.push_back(r.vec());
  }
  const int cands = r.i32();
  for (int i = 0; i < cands; ++i) {
    Candidate c;
    c.view = r.i32();
    c.label = r.i32() != 0;
    c.object = r.vec();
    c.scalars = r.vec();
    if (static_cast<int>(c.scalars.size()) != s.sizes.scalars())
      throw Error(file.string() + ": candidate " + std::to_string(i) + " has " + std::to_string(c.scalars.size()) +
                  " scalar inputs where the cache's layout has " + std::to_string(s.sizes.scalars()) +
                  "; delete it (or pass --resample) to resample");
    s.candidates.push_back(std::move(c));
  }
  return s;
}

Split split_by_scene(const PairSet& set, const std::vector<std::string>& scenes, bool inside) {
  Split s;
  for (int i = 0; i < static_cast<int>(set.views.size()); ++i) {
    const PairSet::View& v = set.views[i];
    const bool in = std::find(scenes.begin(), scenes.end(), v.scene) != scenes.end();
    if (in != inside) continue;
    s.views.push_back(i);
    for (int c = 0; c < v.candidate_count; ++c) s.candidates.push_back(v.first_candidate + c);
  }
  return s;
}

double BinaryMetrics::precision() const {
  const int p = true_positives + false_positives;
  return p > 0 ? static_cast<double>(true_positives) / p : 0.0;
}
double BinaryMetrics::recall() const {
  const int p = true_positives + false_negatives;
  return p > 0 ? static_cast<double>(true_positives) / p : 0.0;
}
double BinaryMetrics::f1() const {
  const double p = precision(), r = recall();
  return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
}

std::vector<double> view_scores(const PairSet& set, const std::vector<int>& views, const std::vector<float>& prob) {
  std::vector<double> out;
  out.reserve(views.size());
  for (int i : views) {
    const PairSet::View& v = set.views[i];
    double best = 0.0;
    for (int c = 0; c < v.candidate_count; ++c) best = std::max(best, static_cast<double>(prob.at(v.first_candidate + c)));
    out.push_back(best);
  }
  return out;
}

BinaryMetrics view_metrics(const PairSet& set, const std::vector<int>& views, const std::vector<double>& scores,
                           double threshold) {
  BinaryMetrics m;
  for (size_t k = 0; k < views.size(); ++k) {
    const bool predicted = views.size() == scores.size() && set.views[views[k]].candidate_count > 0 && scores[k] >= threshold;
    const bool actual = set.views[views[k]].label;
    if (predicted && actual) ++m.true_positives;
    else if (predicted) ++m.false_positives;
    else if (actual) ++m.false_negatives;
    else ++m.true_negatives;
  }
  return m;
}

}  // namespace qnav::siamese
