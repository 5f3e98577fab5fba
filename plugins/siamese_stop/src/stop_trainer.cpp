#include "qnav/siamese_stop/stop_trainer.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <ostream>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "qnav/error.hpp"
#include "qnav/memory/memory_graph.hpp"
#include "qnav/memory/perception.hpp"
#include "qnav/siamese_stop/flight_sampler.hpp"

namespace fs = std::filesystem;

namespace qnav::siamese {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::set<std::string> read_lines(const fs::path& file) {
  std::set<std::string> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.insert(line);
  return out;
}

void write_text(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw Error(tmp.string() + ": cannot write");
  }
  fs::rename(tmp, file);
}

// The episodes to sample: up to episodes_per_scene of each of the first max_scenes scenes.
std::vector<const Episode*> chosen_episodes(const Dataset& d, const StopTrainingOptions& o) {
  std::map<std::string, std::vector<const Episode*>> by_scene;
  for (const auto& e : d.episodes) by_scene[e.scene_id].push_back(&e);
  std::vector<const Episode*> out;
  int scenes = 0;
  for (auto& [scene, eps] : by_scene) {
    if (scenes++ >= o.max_scenes) break;
    for (int i = 0; i < o.episodes_per_scene && i < static_cast<int>(eps.size()); ++i) out.push_back(eps[i]);
  }
  return out;
}

std::vector<std::string> pick_validation_scenes(const PairSet& set, double fraction, std::uint64_t seed) {
  std::vector<std::string> scenes;
  for (const auto& v : set.views) scenes.push_back(v.scene);
  return held_out_scenes(scenes, fraction, seed ^ 0x5ca1ab1eull);
}

// Held-out precision against recall for thresholds 0..1, the chosen threshold marked.
void draw_precision_recall(const PairSet& set, const std::vector<int>& views, const std::vector<double>& scores,
                           double chosen, const fs::path& file) {
  const int size = 480, margin = 50, plot = size - 2 * margin;
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  auto at = [&](double recall, double precision) {
    return cv::Point(margin + static_cast<int>(recall * plot), size - margin - static_cast<int>(precision * plot));
  };
  for (int k = 0; k <= 10; ++k) {
    const double t = k / 10.0;
    cv::line(img, at(t, 0), at(t, 1), cv::Scalar(230, 230, 230));
    cv::line(img, at(0, t), at(1, t), cv::Scalar(230, 230, 230));
    std::ostringstream s;
    s << std::setprecision(1) << std::fixed << t;
    cv::putText(img, s.str(), at(t, 0) + cv::Point(-10, 18), cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0));
    cv::putText(img, s.str(), at(0, t) + cv::Point(-32, 4), cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0));
  }
  cv::rectangle(img, at(0, 1), at(1, 0), cv::Scalar(0, 0, 0));
  std::vector<cv::Point> curve;
  for (int k = 0; k <= 200; ++k) {
    const BinaryMetrics m = view_metrics(set, views, scores, k / 200.0);
    if (m.true_positives + m.false_positives == 0) continue;
    curve.push_back(at(m.recall(), m.precision()));
  }
  if (curve.size() > 1) cv::polylines(img, curve, false, cv::Scalar(200, 80, 0), 2, cv::LINE_AA);
  const BinaryMetrics m = view_metrics(set, views, scores, chosen);
  cv::circle(img, at(m.recall(), m.precision()), 6, cv::Scalar(0, 0, 220), 2, cv::LINE_AA);
  std::ostringstream title;
  title << std::fixed << std::setprecision(3) << "held-out views: threshold " << chosen << "  P " << m.precision()
        << "  R " << m.recall() << "  F1 " << m.f1();
  cv::putText(img, title.str(), cv::Point(8, 22), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "recall", cv::Point(size / 2 - 20, size - 12), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
  cv::putText(img, "precision", cv::Point(4, margin - 8), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
  if (!cv::imwrite(file.string(), img)) throw Error(file.string() + ": cannot write");
}

// Every candidate with its view, labels, held-out flag, the final probability and the scalar
// inputs: what a researcher reads the classifier's mistakes from (or fits another model to).
void write_pairs_csv(const PairSet& set, const std::vector<std::string>& validation_scenes,
                     const std::vector<float>& probability, const fs::path& file) {
  std::ostringstream csv;
  csv << "candidate,view,scene,kind,held_out,view_label,label,probability";
  for (int k = 0; k < set.sizes.scalars(); ++k) csv << "," << scalar_name(k);
  csv << "\n" << std::setprecision(6);
  for (size_t c = 0; c < set.candidates.size(); ++c) {
    const PairSet::Candidate& cand = set.candidates[c];
    const PairSet::View& v = set.views[cand.view];
    const bool held = std::find(validation_scenes.begin(), validation_scenes.end(), v.scene) != validation_scenes.end();
    csv << c << "," << cand.view << "," << v.scene << "," << v.kind << "," << held << "," << v.label << ","
        << cand.label << "," << probability.at(c);
    for (float x : cand.scalars) csv << "," << x;
    csv << "\n";
  }
  write_text(file, csv.str());
}

}  // namespace

StopTrainingReport train_on_pairs(const PairSet& set, const std::vector<std::string>& validation_scenes,
                                  const StopTrainingOptions& o, std::ostream& log) {
  StopTrainingReport r;
  const Split train = split_by_scene(set, validation_scenes, false);
  const Split val = split_by_scene(set, validation_scenes, true);
  for (const auto& v : set.views) {
    const bool held = std::find(validation_scenes.begin(), validation_scenes.end(), v.scene) != validation_scenes.end();
    auto& scenes = held ? r.validation_scenes : r.train_scenes;
    if (std::find(scenes.begin(), scenes.end(), v.scene) == scenes.end()) scenes.push_back(v.scene);
    (held ? r.validation_views : r.train_views) += 1;
    (held ? r.validation_positive_views : r.train_positive_views) += v.label;
  }
  r.train_candidates = static_cast<int>(train.candidates.size());
  r.validation_candidates = static_cast<int>(val.candidates.size());
  if (train.candidates.empty()) throw Error("train-stop: no training candidates (no detections in the sampled views)");

  NetShape shape = o.architecture;
  shape.inputs = set.sizes;
  SiameseNet net(shape, o.seed);
  net.fit_normalisation(set, train.candidates);
  auto trainer = std::make_unique<SiameseTrainer>(net, o.train);
  const bool files = !o.out.empty();
  const fs::path last = o.out / "last.pt", last_adam = o.out / "last_adam.pt", last_epoch = o.out / "last_epoch.txt";
  std::vector<std::string> curve_rows;
  int start = 0;
  if (files && o.resume && o.resume_epochs && fs::exists(last_epoch) && fs::exists(last) && fs::exists(last_adam)) {
    std::ifstream in(last_epoch);
    in >> start;
    net = SiameseNet::load(last);
    if (!(net.shape().inputs == set.sizes))
      throw Error(last.string() + ": the resumed checkpoint's sizes differ from the pair cache's; delete the folder");
    trainer = std::make_unique<SiameseTrainer>(net, o.train);
    trainer->load_state(last_adam);
    std::ifstream csv(o.out / "curves.csv");
    std::string line;
    std::getline(csv, line);  // header
    while (static_cast<int>(curve_rows.size()) < start && std::getline(csv, line)) curve_rows.push_back(line);
    r.epochs_resumed = start;
    log << "train-stop: resuming after epoch " << start << " from " << last.string() << "\n";
  }
  const auto t0 = Clock::now();
  for (int epoch = start; epoch < o.epochs; ++epoch) {
    // One generator per epoch from the seed: a resumed run draws the same batches.
    std::mt19937_64 rng(o.seed * 1000003ull + static_cast<std::uint64_t>(epoch));
    const double train_loss = trainer->epoch(set, train.candidates, rng);
    const double val_loss = trainer->loss(set, val.candidates);
    const std::vector<double> scores = view_scores(set, val.views, net.probabilities(set, val.candidates));
    const BinaryMetrics m = view_metrics(set, val.views, scores, o.threshold);
    std::ostringstream row;
    row << std::setprecision(6) << epoch + 1 << "," << train_loss << "," << val_loss << "," << m.precision() << ","
        << m.recall() << "," << m.f1();
    curve_rows.push_back(row.str());
    log << "train-stop: epoch " << epoch + 1 << "/" << o.epochs << " loss " << train_loss << " held-out loss "
        << val_loss << " P " << m.precision() << " R " << m.recall() << " F1 " << m.f1() << std::endl;
    if (files) {
      // Weights and moments first, then the epoch marker: a kill between them redoes the epoch.
      net.save(last);
      trainer->save_state(last_adam);
      std::string csv = "epoch,train_loss,validation_loss,precision,recall,f1\n";
      for (const auto& l : curve_rows) csv += l + "\n";
      write_text(o.out / "curves.csv", csv);
      write_text(last_epoch, std::to_string(epoch + 1) + "\n");
    }
  }
  r.training_seconds = seconds_since(t0);
  r.final_train_loss = trainer->loss(set, train.candidates);
  r.final_validation_loss = trainer->loss(set, val.candidates);
  const std::vector<float> probability = net.probabilities(set, val.candidates);
  const std::vector<double> scores = view_scores(set, val.views, probability);
  r.validation = view_metrics(set, val.views, scores, o.threshold);
  {
    std::map<std::string, std::pair<std::vector<int>, std::vector<double>>> by_kind;
    for (size_t k = 0; k < val.views.size(); ++k) {
      auto& [views, kind_scores] = by_kind[set.views[val.views[k]].kind];
      views.push_back(val.views[k]);
      kind_scores.push_back(scores[k]);
    }
    for (const auto& [kind, vs] : by_kind)
      r.validation_by_kind.emplace_back(kind, view_metrics(set, vs.first, vs.second, o.threshold));
  }
  for (int c : val.candidates) {
    const bool predicted = probability.at(c) >= o.threshold, actual = set.candidates[c].label;
    if (predicted && actual) ++r.validation_pairs.true_positives;
    else if (predicted) ++r.validation_pairs.false_positives;
    else if (actual) ++r.validation_pairs.false_negatives;
    else ++r.validation_pairs.true_negatives;
  }
  for (int v : val.views) {
    const PairSet::View& view = set.views[v];
    bool any = false;
    for (int c = 0; c < view.candidate_count; ++c) any |= set.candidates[view.first_candidate + c].label;
    r.validation_recognisable_views += view.label && any;
  }
  if (files) {
    r.checkpoint = o.out / "siamese_stop.pt";
    net.save(r.checkpoint);
    write_pairs_csv(set, validation_scenes, net.probabilities(set, {}), o.out / "pairs.csv");
    if (!val.views.empty()) draw_precision_recall(set, val.views, scores, o.threshold, o.out / "precision_recall.png");
  }
  return r;
}

StopTrainingReport train_stop(Pipeline& pipeline, const Dataset& dataset, const fs::path& dataset_dir,
                              const StopTrainingOptions& o, std::ostream& log) {
  if (!pipeline.environment) throw Error("pipeline.environment: 'qnav train-stop' needs an environment");
  if (!pipeline.detector)
    throw Error("pipeline.detector: the siamese stop classifies detections; the config names no detector");
  if (o.use_matcher && !pipeline.feature_matcher)
    throw Error("pipeline.feature_matcher: --matcher counts correspondences with it; the config names none");
  fs::create_directories(o.out);
  const fs::path cache = o.out / "pairs.bin", done_file = o.out / "pairs_done.txt";
  PairSet set;
  std::set<std::string> done;
  if (o.resume && fs::exists(cache) && fs::exists(done_file)) {
    set = PairSet::read(cache);
    done = read_lines(done_file);
    if (!set.views.empty() && set.sizes.matcher != o.use_matcher)
      throw Error(cache.string() + ": sampled " + (set.sizes.matcher ? "with" : "without") +
                  " the matcher count; delete it or match --matcher");
  }
  // Flights in one cache share their budgets: a rerun with other ones would mix flights of two
  // lengths without a word, so it is refused (a new --out, or --resample, starts afresh).
  if (o.flights) {
    std::ostringstream budgets;
    budgets << std::setprecision(9) << "step_limit=" << o.flight.step_limit
            << " max_flight_time=" << o.flight.max_flight_time
            << " max_planning_failures=" << o.flight.max_planning_failures;
    const fs::path file = o.out / "flights.txt";
    const bool flown = std::any_of(done.begin(), done.end(), [](const std::string& id) { return id.rfind("flight:", 0) == 0; });
    std::string recorded;
    if (fs::exists(file)) std::getline(std::ifstream(file) >> std::ws, recorded);
    if (flown && !recorded.empty() && recorded != budgets.str())
      throw Error(file.string() + ": the cached flights were flown with " + recorded + ", this run asks for " +
                  budgets.str() + "; use another --out or --resample");
    write_text(file, budgets.str() + "\n");
  }
  const auto episodes = chosen_episodes(dataset, o);
  const auto t0 = Clock::now();
  MemoryGraph memory(pipeline.settings.memory);
  Perception perception(pipeline, memory);
  int n = 0;
  std::string done_text;
  for (const auto& id : done) done_text += id + "\n";
  // One entry per episode and source in pairs_done.txt: "<id>" (around the goal) and
  // "flight:<id>", so a cache can be extended by the other source and a kill loses one of them.
  auto mark_done = [&](const std::string& id) {
    done.insert(id);
    done_text += id + "\n";
    set.write(cache);
    write_text(done_file, done_text);
  };
  for (const Episode* e : episodes) {
    ++n;
    const std::string flight_id = "flight:" + e->episode_id;
    const bool around = o.around_goal && !done.count(e->episode_id), flight = o.flights && !done.count(flight_id);
    if (!around && !flight) continue;
    pipeline.environment->reset(*e);
    const GroundTruth* truth = pipeline.environment->ground_truth();
    if (!truth) throw Error("pipeline.environment: 'qnav train-stop' labels views with ground truth; it has none");
    const ImageRGB goal = pipeline.environment->goal_image(*e, dataset_dir);
    const std::string where = " (" + e->scene_id + ", " + std::to_string(n) + "/" + std::to_string(episodes.size()) + ")";
    if (around) {
      std::mt19937_64 rng(o.seed ^ std::hash<std::string>{}(e->episode_id));
      SamplerOptions so = o.sampler;
      const EpisodeSamples s = sample_episode(*pipeline.environment, *truth, perception, memory, *e, goal,
                                              pipeline.feature_matcher.get(), o.use_matcher, so, rng, set);
      log << "train-stop: sampled " << e->episode_id << where << ": " << s.views << " views, " << s.positives
          << " positive" << (s.goal_object ? "" : " (no goal object detected in I_g: skipped)") << std::endl;
      mark_done(e->episode_id);
    }
    if (flight) {
      // navigate() resets the environment to the episode's start (sample_episode moved it about);
      // the ground truth is the environment's own object and stays valid through the reset.
      const FlightSamples s = sample_flight(pipeline, *truth, *e, goal, o.flight, o.use_matcher, o.sampler, set);
      log << "train-stop: flew " << e->episode_id << where << ": " << s.decisions << " decisions ("
          << to_string(s.termination) << "), " << s.views << " views, " << s.positives << " positive"
          << (s.goal_object ? "" : " (no goal object detected in I_g: no views)") << std::endl;
      mark_done(flight_id);
    }
  }
  const double sampling = seconds_since(t0);
  const std::vector<std::string> validation = pick_validation_scenes(set, o.validation_fraction, o.seed);
  StopTrainingReport r = train_on_pairs(set, validation, o, log);
  r.sampling_seconds = sampling;
  std::ostringstream md;
  md << std::fixed << std::setprecision(3) << "# qnav train-stop\n\n"
     << "- train scenes: " << r.train_scenes.size() << " (" << r.train_views << " views, " << r.train_positive_views
     << " positive; " << r.train_candidates << " candidates)\n"
     << "- held-out train scenes: " << r.validation_scenes.size() << " (" << r.validation_views << " views, "
     << r.validation_positive_views << " positive; " << r.validation_candidates << " candidates):";
  for (const auto& s : r.validation_scenes) md << " " << s;
  md << "\n- views: "
     << (o.around_goal && o.flights ? "around each goal and along each flight"
         : o.flights               ? "along each flight"
                                   : "around each goal")
     << "\n- epochs: " << o.epochs << " (resumed after " << r.epochs_resumed << ")\n"
     << "- final loss: train " << r.final_train_loss << ", held-out " << r.final_validation_loss << "\n"
     << "- held-out views at threshold " << o.threshold << ": precision " << r.validation.precision() << ", recall "
     << r.validation.recall() << ", F1 " << r.validation.f1() << " (TP " << r.validation.true_positives << ", FP "
     << r.validation.false_positives << ", FN " << r.validation.false_negatives << ", TN "
     << r.validation.true_negatives << ")\n"
     ;
  for (const auto& [kind, m] : r.validation_by_kind)
    md << "  - " << kind << " views: precision " << m.precision() << ", recall " << m.recall() << ", F1 " << m.f1()
       << " (TP " << m.true_positives << ", FP " << m.false_positives << ", FN " << m.false_negatives << ", TN "
       << m.true_negatives << ")\n";
  md << "- held-out pairs (goal, detection) at threshold " << o.threshold << ": precision "
     << r.validation_pairs.precision() << ", recall " << r.validation_pairs.recall() << ", F1 "
     << r.validation_pairs.f1() << " (TP " << r.validation_pairs.true_positives << ", FP "
     << r.validation_pairs.false_positives << ", FN " << r.validation_pairs.false_negatives << ", TN "
     << r.validation_pairs.true_negatives << ")\n"
     << "- held-out positive views with a detection on the goal: " << r.validation_recognisable_views << " of "
     << r.validation_positive_views << " (the most a stop that reads detections can recall per view)\n"
     << "- this run: sampling " << std::setprecision(1) << r.sampling_seconds << " s, training " << r.training_seconds
     << " s\n";
  write_text(o.out / "summary.md", md.str());
  return r;
}

}  // namespace qnav::siamese

extern "C" const qnav::siamese::TrainerEntry* qnav_siamese_trainer_entry() {
  static const qnav::siamese::TrainerEntry entry{&qnav::siamese::train_stop};
  return &entry;
}
