#include "qnav/gnn_policy/policy_trainer.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "qnav/config/config.hpp"
#include "qnav/error.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/gnn_policy/rollout.hpp"

namespace qnav::gnn {

namespace fs = std::filesystem;

std::vector<std::string> pick_validation_scenes(const std::vector<std::string>& scenes, double fraction,
                                                std::uint64_t seed) {
  return held_out_scenes(scenes, fraction, seed ^ 0x9e3779b97f4a7c15ull);
}

namespace {

// ---- the aggregate imitation set on disk ----

void write_sample(std::string& out, const Sample& s) {
  write_graph(out, s.graph);
  const std::uint32_t n = static_cast<std::uint32_t>(s.expert.size());
  out.append(reinterpret_cast<const char*>(&n), sizeof n);
  out.append(reinterpret_cast<const char*>(s.expert.data()), n * sizeof(float));
  const std::int32_t a = s.action;
  out.append(reinterpret_cast<const char*>(&a), sizeof a);
  for (float v : {s.log_prob, s.value, s.advantage, s.ret}) out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

std::vector<Sample> read_samples(const fs::path& file, size_t bytes) {
  std::ifstream in(file, std::ios::binary);
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (data.size() < bytes) throw Error(file.string() + ": shorter than its recorded size; delete the folder to restart");
  data.resize(bytes);
  std::vector<Sample> out;
  size_t at = 0;
  auto take = [&](void* dst, size_t n) {
    if (at + n > data.size()) throw Error(file.string() + ": a truncated sample");
    std::memcpy(dst, data.data() + at, n);
    at += n;
  };
  while (at < data.size()) {
    Sample s;
    try {
      s.graph = read_graph(data, at);
    } catch (const Error& e) {
      throw Error(file.string() + ": " + e.what());
    }
    std::uint32_t n = 0;
    take(&n, sizeof n);
    if (n != static_cast<std::uint32_t>(s.graph.actions) && n != 0) throw Error(file.string() + ": a corrupt sample");
    s.expert.resize(n);
    take(s.expert.data(), n * sizeof(float));
    std::int32_t a = 0;
    take(&a, sizeof a);
    s.action = a;
    for (float* v : {&s.log_prob, &s.value, &s.advantage, &s.ret}) take(v, sizeof(float));
    out.push_back(std::move(s));
  }
  return out;
}

// ---- curves ----

const char* kCurveHeader =
    "phase,iteration,env_steps,episodes,beta,train_return,train_success,policy_loss,value_loss,entropy,"
    "validation_sr,validation_spl,validation_return,wall_seconds";

std::string curve_row(const IterationLog& l) {
  std::ostringstream s;
  s << std::setprecision(6) << l.phase << "," << l.iteration << "," << l.env_steps << "," << l.episodes << "," << l.beta
    << "," << l.train_return << "," << l.train_success << "," << l.policy_loss << "," << l.value_loss << ","
    << l.entropy << "," << l.validation_sr << "," << l.validation_spl << "," << l.validation_return << ","
    << l.wall_seconds;
  return s.str();
}

IterationLog parse_row(const std::string& line, const fs::path& file) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
  if (f.size() != 14) throw Error(file.string() + ": a curve row of " + std::to_string(f.size()) + " fields: " + line);
  IterationLog l;
  try {
    l.phase = f[0];
    l.iteration = std::stoi(f[1]);
    l.env_steps = std::stol(f[2]);
    l.episodes = std::stoi(f[3]);
    l.beta = std::stod(f[4]);
    l.train_return = std::stod(f[5]);
    l.train_success = std::stod(f[6]);
    l.policy_loss = std::stod(f[7]);
    l.value_loss = std::stod(f[8]);
    l.entropy = std::stod(f[9]);
    l.validation_sr = std::stod(f[10]);
    l.validation_spl = std::stod(f[11]);
    l.validation_return = std::stod(f[12]);
    l.wall_seconds = std::stod(f[13]);
  } catch (const std::logic_error&) {
    throw Error(file.string() + ": a curve row that is not numbers: " + line);
  }
  return l;
}

void write_curves(const fs::path& file, const std::vector<IterationLog>& curve) {
  std::ofstream out(file.string() + ".tmp");
  out << kCurveHeader << "\n";
  for (const auto& l : curve) out << curve_row(l) << "\n";
  out.close();
  fs::rename(file.string() + ".tmp", file);
}

// Validation SR / SPL (top) and the training return (bottom) against environment steps.
void draw_learning_curve(const std::vector<IterationLog>& curve, const fs::path& file) {
  const int W = 640, Hp = 240, margin = 50;
  cv::Mat img(2 * Hp + 40, W, CV_8UC3, cv::Scalar(255, 255, 255));
  long max_steps = 1;
  double lo = 0.0, hi = 1e-9;
  for (const auto& l : curve) {
    max_steps = std::max(max_steps, l.env_steps);
    lo = std::min(lo, l.train_return);
    hi = std::max(hi, l.train_return);
  }
  auto panel = [&](int top, double y0, double y1, const std::string& title,
                   const std::vector<std::pair<std::string, double IterationLog::*>>& series) {
    const cv::Point a(margin, top + 20), b(W - 20, top + Hp - 20);
    cv::rectangle(img, a, b, cv::Scalar(0, 0, 0));
    cv::putText(img, title, cv::Point(margin, top + 14), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
    for (int k = 0; k <= 4; ++k) {
      const double v = y0 + (y1 - y0) * k / 4.0;
      const int y = b.y - (b.y - a.y) * k / 4;
      cv::line(img, cv::Point(a.x, y), cv::Point(b.x, y), cv::Scalar(230, 230, 230));
      std::ostringstream s;
      s << std::setprecision(2) << v;
      cv::putText(img, s.str(), cv::Point(4, y + 4), cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0));
    }
    const cv::Scalar colours[] = {cv::Scalar(200, 80, 0), cv::Scalar(0, 140, 0), cv::Scalar(0, 0, 200)};
    for (size_t s = 0; s < series.size(); ++s) {
      std::vector<cv::Point> pts;
      for (const auto& l : curve) {
        const double v = l.*(series[s].second);
        pts.emplace_back(a.x + static_cast<int>((b.x - a.x) * double(l.env_steps) / double(max_steps)),
                         b.y - static_cast<int>((b.y - a.y) * (v - y0) / std::max(1e-9, y1 - y0)));
      }
      if (pts.size() > 1) cv::polylines(img, pts, false, colours[s], 2, cv::LINE_AA);
      for (const auto& p : pts) cv::circle(img, p, 3, colours[s], -1, cv::LINE_AA);
      cv::putText(img, series[s].first, cv::Point(b.x - 170, a.y + 16 + 14 * static_cast<int>(s)),
                  cv::FONT_HERSHEY_SIMPLEX, 0.4, colours[s]);
    }
  };
  panel(0, 0.0, 1.0, "validation (argmax policy)",
        {{"SR", &IterationLog::validation_sr}, {"SPL", &IterationLog::validation_spl}});
  panel(Hp, lo, hi, "training episodes: mean return (Eq. 2)", {{"return", &IterationLog::train_return}});
  std::ostringstream x;
  x << "environment steps (decisions), 0 .. " << max_steps;
  cv::putText(img, x.str(), cv::Point(W / 2 - 120, 2 * Hp + 28), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
  if (!cv::imwrite(file.string(), img)) throw Error(file.string() + ": cannot write");
}

std::uint64_t mix(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  std::uint64_t h = seed * 0x9e3779b97f4a7c15ull + a * 0xbf58476d1ce4e5b9ull + b * 0x94d049bb133111ebull;
  h ^= h >> 31;
  return h;
}

int goal_width(Pipeline& p) {
  if (!p.observation_encoder) return 0;
  const ImageRGB grey(p.settings.camera.width, p.settings.camera.height, 128);
  return static_cast<int>(p.observation_encoder->encode(grey).size());
}

struct State {
  int iterations_done = 0;
  long env_steps = 0;
  int episodes = 0;
  size_t sample_bytes = 0;
  int best_iteration = -1;
  std::string options;  // the run's settings: a resume must not mix two
};

State read_state(const fs::path& file) {
  State s;
  std::ifstream in(file);
  std::string key;
  while (in >> key) {
    if (key == "iterations_done") in >> s.iterations_done;
    else if (key == "env_steps") in >> s.env_steps;
    else if (key == "episodes") in >> s.episodes;
    else if (key == "sample_bytes") in >> s.sample_bytes;
    else if (key == "best_iteration") in >> s.best_iteration;
    else if (key == "options") std::getline(in >> std::ws, s.options);
    else throw Error(file.string() + ": unknown entry '" + key + "'");
  }
  return s;
}

void write_state(const fs::path& file, const State& s) {
  std::ofstream out(file.string() + ".tmp");
  out << "iterations_done " << s.iterations_done << "\nenv_steps " << s.env_steps << "\nepisodes " << s.episodes
      << "\nsample_bytes " << s.sample_bytes << "\nbest_iteration " << s.best_iteration << "\noptions " << s.options
      << "\n";
  out.close();
  fs::rename(file.string() + ".tmp", file);
}

// The number after "dagger=" in a fingerprint, and the fingerprint with it blanked.
std::pair<int, std::string> split_dagger(const std::string& f) {
  const size_t at = f.find(" dagger=");
  if (at == std::string::npos) return {-1, f};
  const size_t from = at + 8, to = f.find('x', from);
  if (to == std::string::npos) return {-1, f};
  try {
    return {std::stoi(f.substr(from, to - from)), f.substr(0, from) + "*" + f.substr(to)};
  } catch (const std::logic_error&) {
    return {-1, f};
  }
}

// Whether a run with settings `now` continues the one recorded as `there` after `done`
// iterations: the same settings, or more imitation iterations where no PPO iteration has run
// yet (imitation comes first, so its count may grow only until PPO starts).
bool continues(const std::string& there, const std::string& now, int done) {
  if (there == now) return true;
  const auto [was, there_rest] = split_dagger(there);
  const auto [is, now_rest] = split_dagger(now);
  return was >= 0 && is > was && done <= was && there_rest == now_rest;
}

// The settings a resumed run must share with the run it continues (the iteration counts may
// grow: a finished run can be extended by more PPO iterations, and by more imitation
// iterations until its first PPO iteration; `continues` above).
std::string fingerprint(const PolicyTrainingOptions& o, const NetShape& shape) {
  std::ostringstream s;
  s << std::setprecision(9) << "seed=" << o.seed << " net=[" << describe(shape) << "] scenes=" << o.max_scenes
    << " validation=" << o.validation_fraction << "/" << o.validation_episodes << "/" << o.validation_step_limit
    << " step_limit=" << o.step_limit << " dagger=" << o.dagger_iterations << "x" << o.episodes_per_iteration
    << " beta_decay=" << o.beta_decay << " epochs=" << o.imitation_epochs << " lr=" << o.imitation_learning_rate
    << " temperature=" << o.temperature << (o.expert == "true_path" ? "" : " expert=" + o.expert)
    << (o.explorer_label == "committed" ? "" : " explorer_label=" + o.explorer_label)
    << " ppo_episodes=" << o.ppo_episodes << " ppo_epochs=" << o.ppo_epochs
    << " ppo_lr=" << o.ppo_learning_rate << " clip=" << o.ppo.clip << " gamma=" << o.gamma << " lambda=" << o.lambda
    << " batch=" << o.batch_size << " reward=" << o.reward.omega_d << "/" << o.reward.omega_s << "/"
    << o.reward.goal_reward;
  return s.str();
}

fs::path weights_of(const fs::path& out, int iteration) {
  return out / ("iteration_" + std::to_string(iteration + 1) + ".pt");
}
fs::path adam_of(const fs::path& out, int iteration) {
  return out / ("iteration_" + std::to_string(iteration + 1) + "_adam.pt");
}

// Minibatches over `indices`, shuffled by `rng`.
template <class Fn>
void for_minibatches(std::vector<const Sample*> items, int batch, std::mt19937_64& rng, Fn&& fn) {
  std::shuffle(items.begin(), items.end(), rng);
  for (size_t at = 0; at < items.size(); at += batch) {
    std::vector<const Sample*> b(items.begin() + at, items.begin() + std::min(items.size(), at + batch));
    fn(b);
  }
}

}  // namespace

PolicyTrainingReport train_policy(Pipeline& pipeline, const Dataset& dataset, const fs::path& dataset_dir,
                                  const PolicyTrainingOptions& o, std::ostream& log) {
  if (o.out.empty()) throw Error("train: no output folder");
  // One intra-op thread: threaded reductions may add in another order from run to run, and a
  // run must repeat bit for bit (the renderer keeps the cores busy during rollouts anyway).
  set_torch_threads(1);
  fs::create_directories(o.out);
  PolicyTrainingReport report;

  // Scenes: the first max_scenes train scenes by id, a fraction held out for validation.
  std::vector<std::string> scenes;
  for (const Episode& e : dataset.episodes) scenes.push_back(e.scene_id);
  std::sort(scenes.begin(), scenes.end());
  scenes.erase(std::unique(scenes.begin(), scenes.end()), scenes.end());
  if (static_cast<int>(scenes.size()) > o.max_scenes) scenes.resize(static_cast<size_t>(o.max_scenes));
  if (scenes.size() < 2) throw Error("train: the train split has " + std::to_string(scenes.size()) +
                                     " scene(s); training needs at least 2 (one to hold out)");
  report.validation_scenes = pick_validation_scenes(scenes, o.validation_fraction, o.seed);
  std::vector<const Episode*> train_eps, val_eps;
  for (const Episode& e : dataset.episodes) {
    if (!std::binary_search(scenes.begin(), scenes.end(), e.scene_id)) continue;
    const bool held = std::binary_search(report.validation_scenes.begin(), report.validation_scenes.end(), e.scene_id);
    (held ? val_eps : train_eps).push_back(&e);
  }
  for (const auto& s : scenes)
    if (!std::binary_search(report.validation_scenes.begin(), report.validation_scenes.end(), s))
      report.train_scenes.push_back(s);
  if (train_eps.empty() || val_eps.empty()) throw Error("train: no train or no validation episodes");
  // Every held-out episode, for choosing among the iterations with the deployed pipeline
  // afterwards (`qnav eval ... eval.episode_ids=[...]`, summary.md): the few flown after each
  // iteration are a noisy guide, and the trainer's rollouts are not the plugin's flights.
  std::string held_out_ids;  // comma-separated, as eval.episode_ids takes them
  {
    std::ofstream ids(o.out / "validation_episodes.txt");
    for (const Episode* e : val_eps) {
      ids << e->episode_id << "\n";
      held_out_ids += (held_out_ids.empty() ? "" : ",") + e->episode_id;
    }
  }
  const size_t held_out_count = val_eps.size();
  if (static_cast<int>(val_eps.size()) > o.validation_episodes) val_eps.resize(static_cast<size_t>(o.validation_episodes));

  NetShape shape = o.shape;
  shape.goal_embedding = goal_width(pipeline);
  PolicyNet net(shape, o.seed);
  auto optimizer = std::make_unique<PolicyOptimizer>(net, o.imitation_learning_rate);
  std::vector<Sample> aggregate;
  State state;
  const fs::path samples_file = o.out / "samples.bin", state_file = o.out / "state.txt";
  const std::string settings = fingerprint(o, shape);
  if (o.resume && fs::exists(state_file)) {
    state = read_state(state_file);
    if (!continues(state.options, settings, state.iterations_done))
      throw Error(state_file.string() + ": the run there used other settings; rerun with --fresh (or another --out) "
                  "to start again.\n  there: " + state.options + "\n  now:   " + settings);
    if (state.iterations_done > 0) {
      net = PolicyNet::load(weights_of(o.out, state.iterations_done - 1));
      // The optimiser follows the loaded weights (it holds their tensors).
      optimizer = std::make_unique<PolicyOptimizer>(net, o.imitation_learning_rate);
      optimizer->load_state(adam_of(o.out, state.iterations_done - 1));
    }
    aggregate = read_samples(samples_file, state.sample_bytes);
    std::ifstream in(o.out / "curves.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line))
      if (!line.empty()) report.curve.push_back(parse_row(line, o.out / "curves.csv"));
    report.curve.resize(std::min(report.curve.size(), static_cast<size_t>(state.iterations_done)));
    report.iterations_resumed = state.iterations_done;
    log << "train: resuming after iteration " << state.iterations_done << " (" << aggregate.size()
        << " imitation samples)\n";
  } else {
    for (const auto& f : fs::directory_iterator(o.out))
      if (f.path().extension() == ".pt" || f.path().filename() == "samples.bin" || f.path().filename() == "state.txt" ||
          f.path().filename() == "curves.csv")
        fs::remove(f.path());
  }
  state.options = settings;
  // Drop what a killed iteration appended after the last finished one.
  if (fs::exists(samples_file)) fs::resize_file(samples_file, state.sample_bytes);
  report.best_iteration = state.best_iteration;
  if (report.best_iteration >= 0 && report.best_iteration < static_cast<int>(report.curve.size()))
    report.best_sr = report.curve[report.best_iteration].validation_sr,
    report.best_spl = report.curve[report.best_iteration].validation_spl;

  RolloutOptions ro;
  ro.temperature = o.temperature;
  // The observable expert's explorer: memory_greedy with the pipeline's settings.
  std::unique_ptr<SelectionPolicy> explorer, explorer_label;
  if (o.explorer_label != "committed" && o.explorer_label != "raw")
    throw Error("train: --explorer-label is committed or raw (got '" + o.explorer_label + "')");
  if (o.expert == "observable") {
    const Config c = Config::parse("explorer: {type: memory_greedy}\nlabel: {type: memory_greedy, commit: false}\n",
                                   "qnav train --expert observable");
    explorer = PluginRegistry::global().create<SelectionPolicy>(c.stage("explorer"), pipeline.settings);
    ro.exploration_expert = explorer.get();
    if (o.explorer_label == "raw") {
      explorer_label = PluginRegistry::global().create<SelectionPolicy>(c.stage("label"), pipeline.settings);
      ro.exploration_label = explorer_label.get();
    }
  } else if (o.expert != "true_path") {
    throw Error("train: --expert is true_path or observable (got '" + o.expert + "')");
  } else if (o.explorer_label != "committed") {
    throw Error("train: --explorer-label raw needs --expert observable");
  }
  ro.step_limit = o.step_limit;
  ro.reward = o.reward;
  ro.gamma = o.gamma;
  ro.lambda = o.lambda;
  const int total = o.dagger_iterations + o.ppo_iterations;
  for (int it = state.iterations_done; it < total; ++it) {
    const auto t0 = std::chrono::steady_clock::now();
    IterationLog l;
    l.iteration = it;
    const bool imitation = it < o.dagger_iterations;
    l.phase = imitation ? "imitation" : "ppo";
    l.beta = imitation ? std::pow(o.beta_decay, it) : 0.0;
    // This iteration's training episodes, drawn from the train part.
    std::mt19937_64 draw(mix(o.seed, 1, static_cast<std::uint64_t>(it)));
    std::vector<const Episode*> pool = train_eps;
    std::shuffle(pool.begin(), pool.end(), draw);
    const int n = imitation ? o.episodes_per_iteration : o.ppo_episodes;
    std::vector<Sample> fresh;
    double returns = 0.0, successes = 0.0;
    for (int k = 0; k < n; ++k) {
      const Episode& ep = *pool[static_cast<size_t>(k) % pool.size()];
      RolloutOptions r = ro;
      r.beta = l.beta;
      r.behaviour = imitation ? Behaviour::argmax : Behaviour::sample;
      r.label = imitation;
      if (!r.label) r.exploration_expert = r.exploration_label = nullptr;  // PPO: no labels, no explorer to ask
      EpisodeRollout out = run_rollout(pipeline, ep, dataset_dir, net, r, mix(o.seed, 2, it * 1000003ull + k));
      returns += out.episode_return;
      successes += out.success ? 1 : 0;
      state.env_steps += static_cast<long>(out.samples.size());
      ++state.episodes;
      log << "train: " << l.phase << " " << it + 1 << "/" << total << " episode " << k + 1 << "/" << n << " "
          << ep.episode_id << ": " << out.samples.size() << " decisions (" << out.expert_decisions << " by the expert), "
          << out.termination << (out.success ? ", success" : "") << ", return " << std::setprecision(3)
          << out.episode_return << "\n"
          << std::flush;
      // Imitation trains the value head on Monte-Carlo returns: the GAE return would be built
      // on the value estimates of whichever network flew (at first an untrained one).
      if (imitation)
        for (size_t j = 0; j < out.samples.size(); ++j) out.samples[j].ret = out.returns[j];
      for (auto& s : out.samples) fresh.push_back(std::move(s));
    }
    l.env_steps = state.env_steps;
    l.episodes = state.episodes;
    l.train_return = returns / std::max(1, n);
    l.train_success = successes / std::max(1, n);

    std::mt19937_64 shuffle(mix(o.seed, 3, static_cast<std::uint64_t>(it)));
    int steps = 0;
    if (imitation) {
      // DAgger: aggregate, then train on everything labelled so far.
      std::string bytes;
      for (auto& s : fresh)
        if (!s.expert.empty()) {
          write_sample(bytes, s);
          aggregate.push_back(std::move(s));
        }
      std::ofstream append(samples_file, std::ios::binary | std::ios::app);
      append.write(bytes.data(), static_cast<long>(bytes.size()));
      append.flush();
      if (!append) throw Error(samples_file.string() + ": cannot append the iteration's samples (disk full?)");
      state.sample_bytes += bytes.size();
      optimizer->set_learning_rate(o.imitation_learning_rate);
      std::vector<const Sample*> items;
      for (const auto& s : aggregate) items.push_back(&s);
      for (int e = 0; e < o.imitation_epochs; ++e)
        for_minibatches(items, o.batch_size, shuffle, [&](const std::vector<const Sample*>& b) {
          const Losses x = optimizer->imitation_step(b, o.value_coefficient);
          l.policy_loss += x.policy, l.value_loss += x.value, l.entropy += x.entropy, ++steps;
        });
    } else {
      optimizer->set_learning_rate(o.ppo_learning_rate);
      std::vector<const Sample*> items;
      for (const auto& s : fresh) items.push_back(&s);
      for (int e = 0; e < o.ppo_epochs; ++e)
        for_minibatches(items, o.batch_size, shuffle, [&](const std::vector<const Sample*>& b) {
          const Losses x = optimizer->ppo_step(b, o.ppo);
          l.policy_loss += x.policy, l.value_loss += x.value, l.entropy += x.entropy, ++steps;
        });
    }
    if (steps > 0) l.policy_loss /= steps, l.value_loss /= steps, l.entropy /= steps;

    // Validation: the deployed policy (argmax) on the held-out scenes.
    double sr = 0.0, spl = 0.0, ret = 0.0;
    for (size_t k = 0; k < val_eps.size(); ++k) {
      RolloutOptions r = ro;
      r.beta = 0.0;
      r.behaviour = Behaviour::argmax;
      r.label = false;  // the deployed policy alone: no expert label needed
      r.exploration_expert = r.exploration_label = nullptr;
      r.step_limit = o.validation_step_limit > 0 ? o.validation_step_limit : pipeline.settings.task.step_limit;
      const EpisodeRollout out = run_rollout(pipeline, *val_eps[k], dataset_dir, net, r, mix(o.seed, 4, k));
      sr += out.success ? 1 : 0;
      spl += out.spl;
      ret += out.episode_return;
    }
    l.validation_sr = sr / val_eps.size();
    l.validation_spl = spl / val_eps.size();
    l.validation_return = ret / val_eps.size();
    l.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report.curve.push_back(l);
    log << "train: " << l.phase << " " << it + 1 << "/" << total << ": loss " << std::setprecision(4) << l.policy_loss
        << " value " << l.value_loss << " entropy " << l.entropy << "; validation SR " << l.validation_sr << " SPL "
        << l.validation_spl << " (" << val_eps.size() << " episodes); " << std::setprecision(3) << l.wall_seconds
        << " s\n"
        << std::flush;

    // This iteration's files first, state.txt (naming the iteration) last: a kill before the
    // state is written resumes at the previous iteration, whose files are still there.
    net.save(weights_of(o.out, it));
    optimizer->save_state(adam_of(o.out, it));
    if (report.best_iteration < 0 || l.validation_sr > report.best_sr ||
        (l.validation_sr == report.best_sr && l.validation_spl > report.best_spl))
      report.best_iteration = it, report.best_sr = l.validation_sr, report.best_spl = l.validation_spl;
    state.iterations_done = it + 1;
    state.best_iteration = report.best_iteration;
    write_curves(o.out / "curves.csv", report.curve);
    write_state(state_file, state);
    // Every iteration's weights stay (2 MB each; what a choice among them after the run needs);
    // only the last optimiser state is kept, for a resume.
    for (int old = 0; old < it; ++old) fs::remove(adam_of(o.out, old));
    draw_learning_curve(report.curve, o.out / "learning_curve.png");
  }
  // The best-validated weights under the name the docs give (copied anew on every run, so a
  // resumed or extended run ends with its own best).
  report.checkpoint = o.out / "gnn_pointer.pt";
  if (report.best_iteration >= 0)
    fs::copy_file(weights_of(o.out, report.best_iteration), report.checkpoint, fs::copy_options::overwrite_existing);

  std::ofstream md(o.out / "summary.md");
  md << "# qnav train: learned action-node policy\n\n"
     << "- network: " << describe(net.shape()) << "\n"
     << "- train scenes: " << report.train_scenes.size() << " (" << train_eps.size() << " episodes)\n"
     << "- validation scenes:";
  for (const auto& s : report.validation_scenes) md << " " << s;
  md << " (" << val_eps.size() << " episodes flown after each iteration)\n"
     << "- decisions per training episode at most " << o.step_limit << ", per validation episode "
     << (o.validation_step_limit > 0 ? o.validation_step_limit : pipeline.settings.task.step_limit) << "; imitation samples " << aggregate.size()
     << "; environment steps " << state.env_steps << " over " << state.episodes << " training episodes\n"
     << "- best validation: iteration " << report.best_iteration + 1 << ", SR " << report.best_sr << ", SPL "
     << report.best_spl << " -> gnn_pointer.pt\n"
     << "- to compare iterations as deployed (the plugin, its commitment, the task's flight budget) on all "
     << held_out_count << " held-out episodes (validation_episodes.txt): `qnav eval CONFIG dataset.split=train "
        "'eval.episode_ids=["
     << held_out_ids << "]' pipeline.selection_policy.checkpoint=" << o.out.string()
     << "/iteration_N.pt`, with the config and dataset overrides given to `qnav train`\n\n"
     << "| phase | iteration | env steps | beta | train return | train SR | policy loss | value loss | entropy | "
        "val SR | val SPL | wall s |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  md << std::setprecision(3);
  for (const auto& l : report.curve)
    md << "| " << l.phase << " | " << l.iteration + 1 << " | " << l.env_steps << " | " << l.beta << " | "
       << l.train_return << " | " << l.train_success << " | " << l.policy_loss << " | " << l.value_loss << " | "
       << l.entropy << " | " << l.validation_sr << " | " << l.validation_spl << " | " << l.wall_seconds << " |\n";
  return report;
}

}  // namespace qnav::gnn

extern "C" const qnav::gnn::TrainerEntry* qnav_gnn_trainer_entry() {
  static const qnav::gnn::TrainerEntry entry{
      &qnav::gnn::train_policy, [](const std::vector<std::filesystem::path>& in, const std::filesystem::path& out) {
        qnav::gnn::PolicyNet::average(in).save(out);
      }};
  return &entry;
}
