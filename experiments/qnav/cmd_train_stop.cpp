// qnav train-stop CONFIG [options] [key.path=value ...]: trains the learned Siamese stop on
// the train split (libqnav_siamese does the sampling and training; this file parses and wires).
#include <filesystem>
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "qnav/config/config.hpp"
#include "qnav/episode_io.hpp"
#include "qnav/pipeline.hpp"
#include "qnav/siamese_stop/stop_trainer.hpp"

namespace fs = std::filesystem;

namespace qnav::cli {

void help_train_stop() {
  std::cout << "usage: qnav train-stop CONFIG [--out DIR] [--fresh | --resample] [--epochs N] [--scenes N]\n"
               "                        [--episodes-per-scene N] [--threshold P] [--matcher] [--views around|flights|both]\n"
               "                        [key.path=value ...]\n\n"
               "Trains the learned Siamese stop (stop_criterion type 'siamese') for the config's detector and\n"
               "encoders. Labelled views come from the TRAIN split only (generated first, as 'qnav dataset'\n"
               "does, when missing): around each episode's goal, views within the success distance that see\n"
               "it, views of other instances of its category, views from 1.5-3 m, occluded and random views,\n"
               "labelled with the simulator's success test and passed through the config's own perception\n"
               "stages. A fifth of the used train scenes (by scene id) is held out. Adam + binary\n"
               "cross-entropy, seeded by the config's seed.\n\n"
               "  --out DIR              output folder (default results/train_stop/<config name>)\n"
               "  --fresh                train from epoch 0 on the folder's pair cache (no resume of epochs)\n"
               "  --resample             also render and label the pairs again\n"
               "  --projection N         width of each Siamese projection (default 32; 0: none, the MLP reads the\n"
               "                         scalar similarities alone)\n"
               "  --hidden N             width of the MLP's hidden layer (default 64)\n"
               "  --learning-rate X      Adam's step size (default 0.002)\n"
               "  --weight-decay X       Adam's L2 weight decay (default 0.0001)\n"
               "  --resume               resume (the default; kept for scripts)\n"
               "  --epochs N             training epochs (default 60)\n"
               "  --scenes N             train scenes used (default 40)\n"
               "  --episodes-per-scene N episodes of each scene (default 3)\n"
               "  --threshold P          stop threshold the held-out precision / recall / F1 are reported at (0.5)\n"
               "  --matcher              add pipeline.feature_matcher's inlier count between I_g and the view\n"
               "  --views SOURCE         around: views sampled around each goal (default); flights: the config's\n"
               "                         own flight of each episode, one view per decision, with a stop that\n"
               "                         never fires (budgets from task.*); both\n\n"
               "Writes DIR/siamese_stop.pt (set pipeline.stop_criterion.checkpoint to it), curves.csv,\n"
               "precision_recall.png, summary.md, and the resumable state (pairs.bin, last.pt, ...).\n";
}

int run_train_stop(const Args& args) {
  Args rest;
  siamese::StopTrainingOptions o;
  std::string out;
  bool resample = false;
  auto number = [&](size_t& i, const std::string& name) -> std::string {
    if (i + 1 >= args.size()) throw Error("train-stop: " + name + " needs a value");
    return args[++i];
  };
  try {
    for (size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (a == "--out") out = number(i, a);
      else if (a == "--fresh") o.resume = false;
      else if (a == "--resume") o.resume = true;
      else if (a == "--matcher") o.use_matcher = true;
      else if (a == "--epochs") o.epochs = std::stoi(number(i, a));
      else if (a == "--scenes") o.max_scenes = std::stoi(number(i, a));
      else if (a == "--episodes-per-scene") o.episodes_per_scene = std::stoi(number(i, a));
      else if (a == "--threshold") o.threshold = std::stod(number(i, a));
      else if (a == "--projection") o.architecture.projection = std::stoi(number(i, a));
      else if (a == "--hidden") o.architecture.hidden = std::stoi(number(i, a));
      else if (a == "--learning-rate") o.train.learning_rate = std::stod(number(i, a));
      else if (a == "--weight-decay") o.train.weight_decay = std::stod(number(i, a));
      else if (a == "--resample") o.resume = false, resample = true;
      else if (a == "--views") {
        const std::string v = number(i, a);
        if (v != "around" && v != "flights" && v != "both")
          return usage_error("train-stop: --views is around, flights or both (got '" + v + "')", help_train_stop);
        o.around_goal = v != "flights";
        o.flights = v != "around";
      }
      else rest.push_back(a);
    }
  } catch (const std::logic_error&) {
    return usage_error("train-stop: a numeric option has a value that is not a number", help_train_stop);
  }
  if (o.epochs < 1 || o.max_scenes < 2 || o.episodes_per_scene < 1 || !(o.threshold >= 0 && o.threshold <= 1) ||
      o.architecture.projection < 0 || o.architecture.hidden < 1 || !(o.train.learning_rate > 0) ||
      !(o.train.weight_decay >= 0))
    return usage_error("train-stop: --epochs, --episodes-per-scene and --hidden must be at least 1, --projection at least 0, "
                       "--scenes at least 2, --threshold in [0, 1], --learning-rate above 0, --weight-decay at least 0",
                       help_train_stop);
  TrainingSetup setup;
  if (const int rc = prepare_training("train-stop", rest, "pipeline.stop_criterion=null", help_train_stop, setup))
    return rc;
  Pipeline& pipeline = *setup.pipeline;
  const Settings& s = pipeline.settings;
  const std::string file = setup.file;
  o.out = out.empty() ? fs::path("results") / "train_stop" / fs::path(file).stem() : fs::path(out);
  o.seed = static_cast<std::uint64_t>(s.seed);
  o.sampler.success_distance = s.task.success_distance;
  o.sampler.max_depth = s.camera.max_depth;
  o.sampler.clearance = s.agent.body_radius + 0.05;
  // Recorded flights run under the evaluation's budgets.
  o.flight.step_limit = s.task.step_limit;
  o.flight.max_flight_time = s.task.max_flight_time;
  o.flight.max_planning_failures = s.eval.max_planning_failures;
  // --fresh trains from epoch 0 on the cached pairs; --resample renders them again too.
  if (!o.resume && fs::exists(o.out)) {
    for (const char* f : {"last.pt", "last_adam.pt", "last_epoch.txt", "curves.csv"}) fs::remove(o.out / f);
    if (resample)
      for (const char* f : {"pairs.bin", "pairs_done.txt"}) fs::remove(o.out / f);
    o.resume = !resample;  // the pair cache is read back unless resampling
    o.resume_epochs = false;
  }
  std::string error;
  const auto* entry = open_trainer_entry<siamese::TrainerEntry>(
      "train-stop", siamese::kTrainerLibrary, siamese::kTrainerEntrySymbol,
      [](const siamese::TrainerEntry& e) { return e.train_stop != nullptr; }, error);
  if (!entry) return fail(error);
  const siamese::StopTrainingReport r = entry->train_stop(pipeline, setup.dataset, setup.dataset_dir, o, std::cout);
  std::cout << "\n" << std::ifstream(o.out / "summary.md").rdbuf() << "\ncheckpoint: " << r.checkpoint.string()
            << "\nresults: " << o.out.string() << "/summary.md, curves.csv, precision_recall.png\n";
  return 0;
}

}  // namespace qnav::cli
