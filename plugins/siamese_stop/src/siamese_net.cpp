// The one LibTorch translation unit of the learned stop: the network, its checkpoint and its
// training step.
#include "qnav/siamese_stop/siamese_net.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "qnav/error.hpp"
#include "qnav/torch_archive/save_archive.hpp"

namespace qnav::siamese {

namespace {

// The checkpoint's record of its shape, written beside the weights.
// Version 2: the scalars gained the two memory cues (kRecognitionSimilarity, kContextSimilarity).
constexpr std::int64_t kCheckpointVersion = 2;
constexpr const char* kShapeKey = "qnav_siamese_stop_shape";

struct StopNetImpl : torch::nn::Module {
  // projection 0: no embedding branches, the MLP reads the scalars alone (the similarities the
  // memory already computed). The raw embeddings let a 2,500-candidate training set be learnt
  // by heart (train F1 0.99 against 0.74 held out, docs/learned_stop.md); the scalars generalise.
  explicit StopNetImpl(const NetShape& s)
      : embeddings(s.projection > 0),
        observation_projection(embeddings ? register_module("observation_projection",
                                                            torch::nn::Linear(std::max(1, s.inputs.observation),
                                                                              s.projection))
                                          : torch::nn::Linear(nullptr)),
        object_projection(embeddings ? register_module("object_projection",
                                                       torch::nn::Linear(std::max(1, s.inputs.object), s.projection))
                                     : torch::nn::Linear(nullptr)),
        hidden(register_module("hidden", torch::nn::Linear(4 * s.projection + s.inputs.scalars(), s.hidden))),
        output(register_module("output", torch::nn::Linear(s.hidden, 1))),
        scalar_mean(register_buffer("scalar_mean", torch::zeros({s.inputs.scalars()}))),
        scalar_scale(register_buffer("scalar_scale", torch::ones({s.inputs.scalars()}))) {}

  // Logits [N] for goal / view observation embeddings [N, Do], goal / candidate object
  // embeddings [N, Dj] and scalars [N, S].
  torch::Tensor forward(const torch::Tensor& goal_obs, const torch::Tensor& obs, const torch::Tensor& goal_obj,
                        const torch::Tensor& obj, const torch::Tensor& scalars) {
    namespace F = torch::nn::functional;
    const torch::Tensor s = (scalars - scalar_mean) / scalar_scale;
    if (!embeddings) return output(torch::relu(hidden(s))).squeeze(1);
    const auto unit = F::NormalizeFuncOptions().dim(1).eps(1e-8);
    // One projection per embedding kind, shared by the goal and the view (the Siamese pair).
    const torch::Tensor a = torch::relu(observation_projection(F::normalize(goal_obs, unit)));
    const torch::Tensor b = torch::relu(observation_projection(F::normalize(obs, unit)));
    const torch::Tensor x = torch::relu(object_projection(F::normalize(goal_obj, unit)));
    const torch::Tensor y = torch::relu(object_projection(F::normalize(obj, unit)));
    const torch::Tensor h = torch::cat({(a - b).abs(), a * b, (x - y).abs(), x * y, s}, 1);
    return output(torch::relu(hidden(h))).squeeze(1);
  }

  bool embeddings;
  torch::nn::Linear observation_projection, object_projection, hidden, output;
  torch::Tensor scalar_mean, scalar_scale;
};
TORCH_MODULE(StopNet);

torch::Tensor rows(const std::vector<const std::vector<float>*>& v, int width) {
  torch::Tensor t = torch::zeros({static_cast<std::int64_t>(v.size()), std::max(1, width)});
  auto acc = t.accessor<float, 2>();
  for (size_t i = 0; i < v.size(); ++i)
    for (int j = 0; j < width && j < static_cast<int>(v[i]->size()); ++j) acc[i][j] = (*v[i])[j];
  return t;
}

struct Batch {
  torch::Tensor goal_obs, obs, goal_obj, obj, scalars, labels;
};

Batch gather(const PairSet& set, const std::vector<int>& idx, size_t begin, size_t end) {
  std::vector<const std::vector<float>*> go, o, gj, j, s;
  std::vector<float> labels;
  for (size_t k = begin; k < end; ++k) {
    const PairSet::Candidate& c = set.candidates[idx[k]];
    const PairSet::View& v = set.views[c.view];
    go.push_back(&set.goal_observation[v.goal]);
    o.push_back(&set.observation[c.view]);
    gj.push_back(&set.goal_object[v.goal]);
    j.push_back(&c.object);
    s.push_back(&c.scalars);
    labels.push_back(c.label ? 1.0f : 0.0f);
  }
  Batch b;
  b.goal_obs = rows(go, set.sizes.observation);
  b.obs = rows(o, set.sizes.observation);
  b.goal_obj = rows(gj, set.sizes.object);
  b.obj = rows(j, set.sizes.object);
  b.scalars = rows(s, set.sizes.scalars());
  b.labels = torch::tensor(labels);
  return b;
}

std::string sizes_text(const FeatureSizes& s) {
  return "observation embedding " + std::to_string(s.observation) + ", object embedding " + std::to_string(s.object) +
         ", matcher count " + (s.matcher ? "yes" : "no");
}

}  // namespace

struct SiameseNet::Impl {
  NetShape shape;
  StopNet net{nullptr};
};

struct SiameseTrainer::Impl {
  TrainOptions options;
  std::unique_ptr<torch::optim::Adam> adam;
};

SiameseNet::SiameseNet(const NetShape& shape, std::uint64_t seed) : impl_(std::make_unique<Impl>()) {
  if (shape.inputs.observation <= 0 || shape.inputs.object <= 0)
    throw Error("siamese stop: the network needs observation and object embeddings (got " + sizes_text(shape.inputs) +
                ")");
  torch::manual_seed(seed);
  impl_->shape = shape;
  impl_->net = StopNet(shape);
}
SiameseNet::~SiameseNet() = default;
SiameseNet::SiameseNet(SiameseNet&&) noexcept = default;
SiameseNet& SiameseNet::operator=(SiameseNet&&) noexcept = default;

const NetShape& SiameseNet::shape() const { return impl_->shape; }

void SiameseNet::save(const std::filesystem::path& file) const {
  const NetShape& s = impl_->shape;
  torch::serialize::OutputArchive archive;
  impl_->net->save(archive);
  archive.write(kShapeKey, torch::tensor({kCheckpointVersion, static_cast<std::int64_t>(s.inputs.observation),
                                          static_cast<std::int64_t>(s.inputs.object),
                                          static_cast<std::int64_t>(s.inputs.matcher ? 1 : 0),
                                          static_cast<std::int64_t>(s.projection), static_cast<std::int64_t>(s.hidden)},
                                         torch::kInt64));
  save_archive(archive, file);
}

SiameseNet SiameseNet::load(const std::filesystem::path& file) {
  if (!std::filesystem::is_regular_file(file)) throw Error(file.string() + ": no such siamese stop checkpoint");
  torch::serialize::InputArchive archive;
  torch::Tensor record;
  try {
    archive.load_from(file.string());
    archive.read(kShapeKey, record);
  } catch (const c10::Error& e) {
    throw Error(file.string() + ": not a siamese stop checkpoint (" + e.what_without_backtrace() + ")");
  }
  if (record.numel() == 6 && record[0].item<std::int64_t>() == 1)
    throw Error(file.string() + ": a siamese stop checkpoint of version 1, whose inputs lack the memory cues (the best "
                                "sighting's and the surroundings' similarity); train one with 'qnav train-stop CONFIG'");
  if (record.numel() != 6 || record[0].item<std::int64_t>() != kCheckpointVersion)
    throw Error(file.string() + ": siamese stop checkpoint of an unknown version");
  NetShape s;
  s.inputs.observation = static_cast<int>(record[1].item<std::int64_t>());
  s.inputs.object = static_cast<int>(record[2].item<std::int64_t>());
  s.inputs.matcher = record[3].item<std::int64_t>() != 0;
  s.projection = static_cast<int>(record[4].item<std::int64_t>());
  s.hidden = static_cast<int>(record[5].item<std::int64_t>());
  SiameseNet net(s, 0);
  try {
    net.impl_->net->load(archive);
  } catch (const c10::Error& e) {
    throw Error(file.string() + ": its weights do not fit its recorded shape (" + sizes_text(s.inputs) + ", projection " +
                std::to_string(s.projection) + ", hidden " + std::to_string(s.hidden) + "): " +
                e.what_without_backtrace());
  }
  // Every tensor must have the recorded shape; a mismatch would otherwise surface later as a
  // matrix-size error in the middle of an episode.
  const auto& n = *net.impl_->net;
  const bool projections_fit = !n.embeddings || (n.observation_projection->weight.size(1) == s.inputs.observation &&
                                                  n.object_projection->weight.size(1) == s.inputs.object);
  const bool fits = projections_fit && n.hidden->weight.size(1) == 4 * s.projection + s.inputs.scalars() &&
                    n.hidden->weight.size(0) == s.hidden && n.scalar_mean.numel() == s.inputs.scalars();
  if (!fits) throw Error(file.string() + ": its weights do not fit its recorded shape (" + sizes_text(s.inputs) + ")");
  net.impl_->net->eval();
  return net;
}

void SiameseNet::check_inputs(const FeatureSizes& found, const std::string& checkpoint) const {
  const FeatureSizes& want = impl_->shape.inputs;
  if (want == found) return;
  throw Error(checkpoint + ": the checkpoint was trained for " + sizes_text(want) +
              "; the configured encoders give " + sizes_text(found) +
              ". Train one for these encoders with 'qnav train-stop CONFIG' and set its path under checkpoint:");
}

std::vector<float> SiameseNet::probabilities(const FrameFeatures& f) const {
  if (f.candidates.empty()) return {};
  torch::NoGradGuard no_grad;
  const int n = static_cast<int>(f.candidates.size());
  const FeatureSizes& in = impl_->shape.inputs;
  std::vector<const std::vector<float>*> go(n, &f.goal_observation), o(n, &f.observation), gj(n, &f.goal_object), j, s;
  for (const auto& c : f.candidates) j.push_back(&c.object), s.push_back(&c.scalars);
  const torch::Tensor p = torch::sigmoid(impl_->net->forward(rows(go, in.observation), rows(o, in.observation),
                                                             rows(gj, in.object), rows(j, in.object), rows(s, in.scalars())));
  return std::vector<float>(p.data_ptr<float>(), p.data_ptr<float>() + n);
}

std::vector<float> SiameseNet::probabilities(const PairSet& set, const std::vector<int>& indices) const {
  std::vector<int> idx = indices;
  if (idx.empty()) {
    idx.resize(set.candidates.size());
    std::iota(idx.begin(), idx.end(), 0);
  }
  std::vector<float> out(set.candidates.size(), 0.0f);
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  for (size_t b = 0; b < idx.size(); b += 1024) {
    const size_t e = std::min(idx.size(), b + 1024);
    const Batch batch = gather(set, idx, b, e);
    const torch::Tensor p =
        torch::sigmoid(impl_->net->forward(batch.goal_obs, batch.obs, batch.goal_obj, batch.obj, batch.scalars));
    for (size_t k = b; k < e; ++k) out[idx[k]] = p[static_cast<std::int64_t>(k - b)].item<float>();
  }
  return out;
}

void SiameseNet::fit_normalisation(const PairSet& set, const std::vector<int>& indices) {
  if (indices.empty()) return;
  const Batch b = gather(set, indices, 0, indices.size());
  torch::NoGradGuard no_grad;
  impl_->net->scalar_mean.copy_(b.scalars.mean(0));
  impl_->net->scalar_scale.copy_(b.scalars.std(0).clamp_min(1e-3));
}

SiameseTrainer::SiameseTrainer(SiameseNet& net, const TrainOptions& options)
    : impl_(std::make_unique<Impl>()), net_(net) {
  impl_->options = options;
  impl_->adam = std::make_unique<torch::optim::Adam>(
      net.impl_->net->parameters(),
      torch::optim::AdamOptions(options.learning_rate).weight_decay(options.weight_decay));
}
SiameseTrainer::~SiameseTrainer() = default;

double SiameseTrainer::epoch(const PairSet& set, const std::vector<int>& indices, std::mt19937_64& rng) {
  std::vector<int> order = indices;
  std::shuffle(order.begin(), order.end(), rng);
  StopNet& net = net_.impl_->net;
  net->train();
  double total = 0.0;
  const size_t bs = static_cast<size_t>(std::max(1, impl_->options.batch_size));
  for (size_t b = 0; b < order.size(); b += bs) {
    const size_t e = std::min(order.size(), b + bs);
    const Batch batch = gather(set, order, b, e);
    impl_->adam->zero_grad();
    const torch::Tensor logits = net->forward(batch.goal_obs, batch.obs, batch.goal_obj, batch.obj, batch.scalars);
    const torch::Tensor loss = torch::binary_cross_entropy_with_logits(logits, batch.labels);
    loss.backward();
    impl_->adam->step();
    total += loss.item<double>() * static_cast<double>(e - b);
  }
  net->eval();
  return order.empty() ? 0.0 : total / static_cast<double>(order.size());
}

double SiameseTrainer::loss(const PairSet& set, const std::vector<int>& indices) const {
  if (indices.empty()) return 0.0;
  torch::NoGradGuard no_grad;
  StopNet& net = net_.impl_->net;
  net->eval();
  const Batch b = gather(set, indices, 0, indices.size());
  return torch::binary_cross_entropy_with_logits(net->forward(b.goal_obs, b.obs, b.goal_obj, b.obj, b.scalars), b.labels)
      .item<double>();
}

void SiameseTrainer::save_state(const std::filesystem::path& file) const {
  torch::serialize::OutputArchive archive;
  impl_->adam->save(archive);
  save_archive(archive, file);
}

void SiameseTrainer::load_state(const std::filesystem::path& file) {
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(file.string());
    impl_->adam->load(archive);
  } catch (const c10::Error& e) {
    throw Error(file.string() + ": cannot restore the optimiser state (" + e.what_without_backtrace() + ")");
  }
}

}  // namespace qnav::siamese
