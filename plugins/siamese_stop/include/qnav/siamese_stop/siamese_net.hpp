#pragma once
// The learned stop's network (paper, "Implementation Details": "a lightweight Siamese
// classifier following Modular ImageNav"): on frozen embeddings, one shared projection maps
// g^obs and r^obs_t, another maps r^obj_g and the candidate's r^obj; each pair is combined as
// |a - b| and a * b, joined with the normalised scalar inputs (ScalarFeature) and passed
// through a small MLP to one logit: p(the goal instance is in view within the success
// distance). LibTorch stays inside siamese_net.cpp; this header is plain C++.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "qnav/siamese_stop/pair_set.hpp"
#include "qnav/siamese_stop/stop_features.hpp"

namespace qnav::siamese {

struct NetShape {
  FeatureSizes inputs;
  int projection = 32;  // width of each Siamese projection; 0: no embedding branches, the scalars alone
  int hidden = 64;      // width of the MLP's hidden layer
};

struct TrainOptions {
  int batch_size = 128;
  double learning_rate = 2e-3;  // Adam
  double weight_decay = 1e-4;
};

class SiameseNet {
 public:
  // Fresh weights drawn from torch's generator seeded with `seed`.
  SiameseNet(const NetShape& shape, std::uint64_t seed);
  ~SiameseNet();
  SiameseNet(SiameseNet&&) noexcept;
  SiameseNet& operator=(SiameseNet&&) noexcept;

  // A checkpoint: the weights plus the recorded shape (input sizes and architecture) and the
  // scalar normalisation. Throws qnav::Error naming the file when it is missing, not a
  // checkpoint, or its weights disagree with its recorded shape.
  static SiameseNet load(const std::filesystem::path& file);
  void save(const std::filesystem::path& file) const;
  const NetShape& shape() const;

  // Throws qnav::Error naming `checkpoint`, the recorded and the found sizes, when features of
  // `found` sizes cannot go into this network (the checkpoint was trained for other encoders).
  void check_inputs(const FeatureSizes& found, const std::string& checkpoint) const;

  // p for every candidate of one decision, in order.
  std::vector<float> probabilities(const FrameFeatures& features) const;
  // p for the candidates `indices` of a pair set (all of them when empty), indexed like
  // set.candidates (entries outside `indices` stay 0).
  std::vector<float> probabilities(const PairSet& set, const std::vector<int>& indices = {}) const;

  // Sets the scalar inputs' mean and spread from the candidates `indices` (the training part):
  // depths in metres and cosines in [-1, 1] then weigh alike.
  void fit_normalisation(const PairSet& set, const std::vector<int>& indices);

 private:
  friend class SiameseTrainer;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Adam on the binary cross-entropy of candidate labels, in shuffled mini-batches.
class SiameseTrainer {
 public:
  SiameseTrainer(SiameseNet& net, const TrainOptions& options);
  ~SiameseTrainer();
  // One pass over the candidates `indices` in an order drawn from `rng`; the mean loss.
  double epoch(const PairSet& set, const std::vector<int>& indices, std::mt19937_64& rng);
  // Mean loss on `indices` without updating.
  double loss(const PairSet& set, const std::vector<int>& indices) const;
  // The optimiser's moments, so a resumed run continues where the killed one stopped.
  void save_state(const std::filesystem::path& file) const;
  void load_state(const std::filesystem::path& file);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  SiameseNet& net_;
};

}  // namespace qnav::siamese
