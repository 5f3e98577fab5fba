// The one LibTorch translation unit of the learned action-node policy: the network (Eq. 6-9,
// pointer decoder, value head), batches of graphs (stacked nodes, index-list edges), the
// checkpoint and the two training steps (imitation, PPO).
#include "qnav/gnn_policy/policy_net.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "qnav/error.hpp"
#include "qnav/torch_archive/save_archive.hpp"

namespace qnav::gnn {

namespace {

constexpr std::int64_t kCheckpointVersion = 2;  // 2: the score prior's flag (version 1 had none)
constexpr double kInitialPriorScale = 4.0;     // nats per unit of the prior at initialisation
constexpr const char* kShapeKey = "qnav_gnn_policy_shape";

using torch::Tensor;
namespace F = torch::nn::functional;

// ---- batches: the graphs' nodes stacked into one node set per layer (as PyTorch Geometric
// batches), edges as index lists. Attention over the sparse observation layer then costs
// O(edges), not O(nodes^2): the temporal chain gives each node at most three neighbours.

struct Batch {
  std::int64_t graphs = 0;
  Tensor obs, obj, act;                  // [No,Fo] [Nj,Fj] [Na,Fa]
  Tensor obs_src, obs_dst, obs_edge;     // [Eo] [Eo] [Eo,2] (self loops included; feature: length, is-self)
  Tensor cross_src, cross_dst, cross_edge;  // object -> observation: [Ec] [Ec] [Ec,1]
  Tensor act_obs, act_linked, act_graph;    // [Na] long, [Na,1], [Na] long
  Tensor act_prior;                         // [Na,1] (the score prior; zeros when not read)
  Tensor obs_graph;                         // [No] long
  Tensor state, goal;                       // [B,Fs] [B,Fg]
  std::vector<std::int64_t> act_offset;     // first action row of each graph
};

Tensor longs(const std::vector<std::int64_t>& v) { return torch::tensor(v, torch::kLong); }
Tensor floats(const std::vector<float>& v, std::int64_t cols) {
  return torch::from_blob(const_cast<float*>(v.data()), {static_cast<std::int64_t>(v.size()) / cols, cols},
                          torch::kFloat)
      .clone();
}

Batch collate(const std::vector<const PolicyGraph*>& graphs, int goal_width, bool score_prior) {
  Batch b;
  b.graphs = static_cast<std::int64_t>(graphs.size());
  std::vector<float> obs, obj, act, obs_edge, cross_edge, state, goal, linked, prior;
  std::vector<std::int64_t> obs_src, obs_dst, cross_src, cross_dst, act_obs, act_graph, obs_graph;
  std::int64_t no = 0, nj = 0, na = 0;
  for (std::int64_t gi = 0; gi < b.graphs; ++gi) {
    const PolicyGraph& g = *graphs[gi];
    // Sizes and indices are checked here, not trusted: a hand-built graph that disagrees with
    // itself would otherwise read out of bounds.
    const auto bad = [](const std::string& what) { return Error("gnn policy: an inconsistent graph (" + what + ")"); };
    if (g.observation_features.size() != size_t(g.observations) * kObservationFeatures ||
        g.object_features.size() != size_t(g.objects) * kObjectFeatures ||
        g.action_features.size() != size_t(g.actions) * kActionFeatures ||
        g.action_observation.size() != size_t(g.actions) || g.state.size() != size_t(kStateFeatures))
      throw bad("feature rows");
    if (score_prior && g.prior.size() != size_t(g.actions))
      throw bad("the network reads a score prior per action node, the graph has " + std::to_string(g.prior.size()) +
                " for " + std::to_string(g.actions) + " nodes");
    for (int link : g.action_observation)
      if (link < -1 || link >= g.observations) throw bad("an action node's observation link");
    for (const GraphEdge& e : g.observation_edges)
      if (e.from < 0 || e.to < 0 || e.from >= g.observations || e.to >= g.observations) throw bad("an observation edge");
    for (const GraphEdge& e : g.object_edges)
      if (e.from < 0 || e.to < 0 || e.from >= g.objects || e.to >= g.observations) throw bad("an object edge");
    if (g.goal_embedding() != goal_width)
      throw Error("gnn policy: a graph's goal embedding g^obs has " + std::to_string(g.goal_embedding()) +
                  " values, the network takes " + std::to_string(goal_width));
    obs.insert(obs.end(), g.observation_features.begin(), g.observation_features.end());
    obj.insert(obj.end(), g.object_features.begin(), g.object_features.end());
    act.insert(act.end(), g.action_features.begin(), g.action_features.end());
    for (int n = 0; n < g.observations; ++n) {
      obs_src.push_back(no + n), obs_dst.push_back(no + n);  // the self loop of graph attention
      obs_edge.push_back(0.0f), obs_edge.push_back(1.0f);
      obs_graph.push_back(gi);
    }
    for (const GraphEdge& e : g.observation_edges) {
      obs_src.push_back(no + e.from), obs_dst.push_back(no + e.to);
      obs_edge.push_back(e.feature), obs_edge.push_back(0.0f);
    }
    for (const GraphEdge& e : g.object_edges) {
      cross_src.push_back(nj + e.from), cross_dst.push_back(no + e.to);
      cross_edge.push_back(e.feature);
    }
    b.act_offset.push_back(na);
    for (int n = 0; n < g.actions; ++n) {
      const int link = g.action_observation[n];
      act_obs.push_back(link >= 0 ? no + link : 0);
      linked.push_back(link >= 0 ? 1.0f : 0.0f);
      act_graph.push_back(gi);
      prior.push_back(score_prior ? g.prior[n] : 0.0f);
    }
    state.insert(state.end(), g.state.begin(), g.state.end());
    goal.insert(goal.end(), g.goal.begin(), g.goal.end());
    no += g.observations, nj += g.objects, na += g.actions;
  }
  b.obs = floats(obs, kObservationFeatures);
  b.obj = floats(obj, kObjectFeatures);
  b.act = floats(act, kActionFeatures);
  b.obs_src = longs(obs_src), b.obs_dst = longs(obs_dst), b.obs_edge = floats(obs_edge, 2);
  b.cross_src = longs(cross_src), b.cross_dst = longs(cross_dst), b.cross_edge = floats(cross_edge, 1);
  b.act_obs = longs(act_obs), b.act_linked = floats(linked, 1), b.act_graph = longs(act_graph);
  b.act_prior = floats(prior, 1);
  b.obs_graph = longs(obs_graph);
  b.state = floats(state, kStateFeatures);
  b.goal = floats(goal, goal_width + kGoalScalars);
  return b;
}

// Softmax of e [E,K] over the entries that share a segment (the receiving node, or the graph
// of an action node): the attention normalisation of Eq. 6-7 and of the pointer.
// LibTorch 1.13 warns once per process that scatter_reduce is "in beta"; the one reduction we
// use (amax) is stable, and the warning would land in every evaluation log.
struct QuietWarnings final : c10::WarningHandler {
  void process(const c10::SourceLocation&, const std::string&, const bool) override {}
};

Tensor segment_log_softmax(const Tensor& e, const Tensor& segment, std::int64_t segments) {
  if (e.size(0) == 0) return e;
  static QuietWarnings quiet;
  const c10::Warning::WarningHandlerGuard guard(&quiet);
  const Tensor idx = segment.unsqueeze(1).expand_as(e);
  // The shift only keeps exp() finite; softmax does not depend on it, so it needs no gradient.
  const Tensor shift = torch::full({segments, e.size(1)}, -1e30, e.options())
                           .scatter_reduce(0, idx, e.detach(), "amax", true)
                           .index_select(0, segment);
  const Tensor x = e - shift;
  const Tensor sum = torch::zeros({segments, e.size(1)}, e.options()).index_add(0, segment, x.exp());
  return x - sum.clamp_min(1e-30).log().index_select(0, segment);
}
Tensor segment_softmax(const Tensor& e, const Tensor& segment, std::int64_t segments) {
  return segment_log_softmax(e, segment, segments).exp();
}
// Per-segment mean of rows x [N,H].
Tensor segment_mean(const Tensor& x, const Tensor& segment, std::int64_t segments) {
  const Tensor sum = torch::zeros({segments, x.size(1)}, x.options()).index_add(0, segment, x);
  const Tensor count =
      torch::zeros({segments, 1}, x.options()).index_add(0, segment, torch::ones({x.size(0), 1}, x.options()));
  return sum / count.clamp_min(1.0);
}

torch::nn::Sequential mlp(std::int64_t in, std::int64_t hidden, std::int64_t out) {
  return torch::nn::Sequential(torch::nn::Linear(in, hidden), torch::nn::ReLU(), torch::nn::Linear(hidden, out));
}

// ---- one encoder layer: Eq. 6 (EGAT over the observation layer), Eq. 7 (objects ->
// observations), Eq. 8 (MLP_obs), Eq. 9 (observations -> action nodes) ----
struct EncoderLayerImpl : torch::nn::Module {
  EncoderLayerImpl(int hidden, int heads, bool cross)
      : H(hidden), K(heads), d(hidden / heads), cross_layer(cross),
        w_obs(register_module("w_obs", torch::nn::Linear(torch::nn::LinearOptions(hidden, hidden).bias(false)))),
        a_src(register_parameter("a_src", torch::randn({heads, hidden / heads}) * 0.1)),
        a_dst(register_parameter("a_dst", torch::randn({heads, hidden / heads}) * 0.1)),
        w_edge(register_module("w_edge", torch::nn::Linear(2, heads))),
        w_cross(register_module("w_cross", torch::nn::Linear(torch::nn::LinearOptions(hidden, hidden).bias(false)))),
        w_query(register_module("w_query", torch::nn::Linear(torch::nn::LinearOptions(hidden, hidden).bias(false)))),
        // No bias: a constant per head shifts every logit of a softmax segment alike (no effect).
        w_cross_edge(register_module("w_cross_edge", torch::nn::Linear(torch::nn::LinearOptions(1, heads).bias(false)))),
        mlp_obs(register_module("mlp_obs", mlp(2 * hidden, hidden, hidden))),
        norm_obs(register_module("norm_obs", torch::nn::LayerNorm(torch::nn::LayerNormOptions({hidden})))),
        w_c(register_module("w_c", torch::nn::Linear(hidden, hidden))),
        u_c(register_module("u_c", torch::nn::Linear(hidden, hidden))),
        norm_act(register_module("norm_act", torch::nn::LayerNorm(torch::nn::LayerNormOptions({hidden})))) {}

  // h_o [No,H], h_j [Nj,H], h_a [Na,H] -> updated h_o, h_a.
  std::pair<Tensor, Tensor> forward(const Tensor& h_o, const Tensor& h_j, const Tensor& h_a, const Batch& b) {
    const auto No = h_o.size(0), Nj = h_j.size(0);
    // Eq. 6: α_ik = softmax_k LeakyReLU(a_src·W h_i + a_dst·W h_k + w_e·e_ik), h' = ELU(Σ_k α_ik W h_k).
    const Tensor z = w_obs(h_o).view({No, K, d});
    const Tensor s_i = (z * a_src).sum(-1);  // [No,K]
    const Tensor s_k = (z * a_dst).sum(-1);
    const Tensor e = F::leaky_relu(s_i.index_select(0, b.obs_dst) + s_k.index_select(0, b.obs_src) + w_edge(b.obs_edge),
                                   F::LeakyReLUFuncOptions().negative_slope(0.2));  // [Eo,K]
    const Tensor alpha = segment_softmax(e, b.obs_dst, No);
    const Tensor h1 = torch::elu(torch::zeros({No, K, d}, h_o.options())
                                     .index_add(0, b.obs_dst, alpha.unsqueeze(-1) * z.index_select(0, b.obs_src)))
                          .reshape({No, H});
    // Eq. 7: h'' = ELU(Σ_m α^cross_im W_cross h_m) over the objects seen from node i (zero
    // for a node that sees none, and everywhere when cross-layer passing is off).
    Tensor h2 = torch::zeros_like(h1);
    if (cross_layer && Nj > 0 && b.cross_src.size(0) > 0) {
      const Tensor zc = w_cross(h_j).view({Nj, K, d});
      const Tensor q = w_query(h_o).view({No, K, d});
      const Tensor zm = zc.index_select(0, b.cross_src);
      const Tensor ec = (q.index_select(0, b.cross_dst) * zm).sum(-1) / std::sqrt(static_cast<double>(d)) +
                        w_cross_edge(b.cross_edge);  // [Ec,K]
      const Tensor beta = segment_softmax(ec, b.cross_dst, No);
      h2 = torch::elu(torch::zeros({No, K, d}, h_o.options()).index_add(0, b.cross_dst, beta.unsqueeze(-1) * zm))
               .reshape({No, H});
    }
    // Eq. 8: h^{l+1} = MLP_obs([h', h'']).
    const Tensor next_o = norm_obs(h_o + mlp_obs->forward(torch::cat({h1, h2}, -1)));
    // Eq. 9: h_c^{l+1} = W_c h_{i,obs}^{l+1} for the action node's observation node i, plus the
    // node's own features (U_c h_c^l).
    const Tensor linked = No > 0 ? next_o.index_select(0, b.act_obs) * b.act_linked : torch::zeros_like(h_a);
    const Tensor next_a = norm_act(h_a + torch::relu(w_c(linked) + u_c(h_a)));
    return {next_o, next_a};
  }

  int H, K, d;
  bool cross_layer;
  torch::nn::Linear w_obs;
  Tensor a_src, a_dst;
  torch::nn::Linear w_edge, w_cross, w_query, w_cross_edge;
  torch::nn::Sequential mlp_obs;
  torch::nn::LayerNorm norm_obs;
  torch::nn::Linear w_c, u_c;
  torch::nn::LayerNorm norm_act;
};
TORCH_MODULE(EncoderLayer);

struct PolicyModuleImpl : torch::nn::Module {
  explicit PolicyModuleImpl(const NetShape& s) : shape(s) {
    const int H = s.hidden;
    embed_obs = register_module("embed_obs", mlp(kObservationFeatures, H, H));
    embed_obj = register_module("embed_obj", mlp(kObjectFeatures, H, H));
    embed_act = register_module("embed_act", mlp(kActionFeatures, H, H));
    for (int l = 0; l < s.layers; ++l)
      layers.push_back(register_module("layer" + std::to_string(l), EncoderLayer(H, s.heads, s.cross_layer)));
    state_mlp = register_module("state_mlp", mlp(kStateFeatures, H, H));
    goal_mlp = register_module("goal_mlp", mlp(s.goal_embedding + kGoalScalars, H, H));
    pointer_key = register_module("pointer_key", torch::nn::Linear(H, H));
    pointer_query = register_module("pointer_query", torch::nn::Linear(2 * H, H));
    pointer_mlp = register_module("pointer_mlp", torch::nn::Sequential());
    for (int l = 1; l < s.decoder_layers; ++l) {
      pointer_mlp->push_back(torch::nn::Linear(H, H));
      pointer_mlp->push_back(torch::nn::Tanh());
    }
    // No bias on the score: a constant shifts all of a graph's logits alike.
    pointer_mlp->push_back(torch::nn::Linear(torch::nn::LinearOptions(H, 1).bias(false)));
    value_head = register_module("value_head", mlp(4 * H, H, 1));
    if (s.score_prior)
      prior_scale = register_parameter("prior_scale", torch::full({1}, std::log(kInitialPriorScale)));
  }

  // log π over each graph's action nodes [Na] (normalised per graph) and the values [B].
  std::pair<Tensor, Tensor> forward(const Batch& b) {
    Tensor h_o = embed_obs->forward(b.obs);
    const Tensor h_j = embed_obj->forward(b.obj);
    Tensor h_a = embed_act->forward(b.act);
    for (auto& layer : layers) std::tie(h_o, h_a) = layer->forward(h_o, h_j, h_a, b);
    // f_g: g^obs normalised to unit length (encoders differ in scale), then its scalars.
    const int D = shape.goal_embedding;
    Tensor goal = b.goal;
    if (D > 0)
      goal = torch::cat({F::normalize(b.goal.narrow(1, 0, D), F::NormalizeFuncOptions().dim(1).eps(1e-8)),
                         b.goal.narrow(1, D, kGoalScalars)},
                        1);
    const Tensor q = torch::cat({state_mlp->forward(b.state), goal_mlp->forward(goal)}, 1);  // [B,2H]
    // Pointer: u_i = v^T tanh(W_h h_i + W_q q), normalised over the graph's action nodes.
    Tensor u = pointer_mlp->forward(torch::tanh(pointer_key(h_a) + pointer_query(q).index_select(0, b.act_graph)));
    // The score prior: the hand-written rule's preference, scaled by a learned exp(s) > 0.
    if (shape.score_prior) u = u + prior_scale.exp() * b.act_prior;
    const Tensor log_p = segment_log_softmax(u, b.act_graph, b.graphs).squeeze(-1);
    // Value: q with the mean action node and the mean observation node.
    const Tensor act_mean = segment_mean(h_a, b.act_graph, b.graphs);
    const Tensor obs_mean = h_o.size(0) > 0 ? segment_mean(h_o, b.obs_graph, b.graphs) : torch::zeros_like(act_mean);
    const Tensor value = value_head->forward(torch::cat({q, act_mean, obs_mean}, 1)).squeeze(-1);
    return {log_p, value};
  }

  NetShape shape;
  torch::nn::Sequential embed_obs{nullptr}, embed_obj{nullptr}, embed_act{nullptr};
  std::vector<EncoderLayer> layers;
  torch::nn::Sequential state_mlp{nullptr}, goal_mlp{nullptr};
  torch::nn::Linear pointer_key{nullptr}, pointer_query{nullptr};
  torch::nn::Sequential pointer_mlp{nullptr}, value_head{nullptr};
  Tensor prior_scale;  // log of the score prior's scale (NetShape::score_prior only)
};
TORCH_MODULE(PolicyModule);

void check_shape(const NetShape& s) {
  if (s.hidden < 1 || s.layers < 1 || s.heads < 1 || s.decoder_layers < 1 || s.goal_embedding < 0)
    throw Error("gnn policy: every size must be positive (" + describe(s) + ")");
  if (s.hidden % s.heads != 0)
    throw Error("gnn policy: hidden_size " + std::to_string(s.hidden) + " is not a multiple of heads " +
                std::to_string(s.heads));
}

std::vector<const PolicyGraph*> graphs_of(const std::vector<const Sample*>& batch) {
  std::vector<const PolicyGraph*> g;
  g.reserve(batch.size());
  for (const Sample* s : batch) g.push_back(&s->graph);
  return g;
}

// The expert distributions stacked like the batch's action rows (zeros where a sample has none).
Tensor expert_rows(const std::vector<const Sample*>& batch) {
  std::vector<float> v;
  for (const Sample* s : batch)
    for (int j = 0; j < s->graph.actions; ++j) v.push_back(j < static_cast<int>(s->expert.size()) ? s->expert[j] : 0.0f);
  return torch::tensor(v);
}

Tensor column(const std::vector<const Sample*>& batch, float Sample::*field) {
  std::vector<float> v;
  for (const Sample* s : batch) v.push_back(s->*field);
  return torch::tensor(v);
}

// Mean over the batch's graphs of the entropy of π.
Tensor mean_entropy(const Tensor& log_p, const Batch& b) {
  return -torch::zeros({b.graphs}).index_add(0, b.act_graph, log_p.exp() * log_p).mean();
}

}  // namespace

std::string describe(const NetShape& s) {
  return "goal embedding " + std::to_string(s.goal_embedding) + ", hidden " + std::to_string(s.hidden) + ", layers " +
         std::to_string(s.layers) + ", heads " + std::to_string(s.heads) + ", decoder layers " +
         std::to_string(s.decoder_layers) + ", cross-layer " + (s.cross_layer ? "on" : "off") +
         // Only when on, so the training fingerprints of runs from before the option still match.
         (s.score_prior ? ", score prior on" : "");
}

struct PolicyNet::Impl {
  NetShape shape;
  PolicyModule net{nullptr};
};

PolicyNet::PolicyNet(const NetShape& shape, std::uint64_t seed) : impl_(std::make_unique<Impl>()) {
  check_shape(shape);
  torch::manual_seed(seed);
  impl_->shape = shape;
  impl_->net = PolicyModule(shape);
}
PolicyNet::~PolicyNet() = default;
PolicyNet::PolicyNet(PolicyNet&&) noexcept = default;
PolicyNet& PolicyNet::operator=(PolicyNet&&) noexcept = default;
const NetShape& PolicyNet::shape() const { return impl_->shape; }

void PolicyNet::save(const std::filesystem::path& file) const {
  const NetShape& s = impl_->shape;
  torch::serialize::OutputArchive archive;
  impl_->net->save(archive);
  archive.write(kShapeKey, torch::tensor({kCheckpointVersion, std::int64_t(s.goal_embedding), std::int64_t(s.hidden),
                                          std::int64_t(s.layers), std::int64_t(s.heads), std::int64_t(s.decoder_layers),
                                          std::int64_t(s.cross_layer ? 1 : 0), std::int64_t(kObservationFeatures),
                                          std::int64_t(kObjectFeatures), std::int64_t(kActionFeatures),
                                          std::int64_t(kStateFeatures), std::int64_t(kGoalScalars),
                                          std::int64_t(s.score_prior ? 1 : 0)},
                                         torch::kInt64));
  save_archive(archive, file);
}

PolicyNet PolicyNet::load(const std::filesystem::path& file) {
  if (!std::filesystem::is_regular_file(file)) throw Error(file.string() + ": no such gnn policy checkpoint");
  torch::serialize::InputArchive archive;
  Tensor meta;
  try {
    archive.load_from(file.string());
    archive.read(kShapeKey, meta);
  } catch (const c10::Error&) {
    throw Error(file.string() + ": not a gnn policy checkpoint (no recorded shape; train one with 'qnav train')");
  }
  // Version 1 (12 entries) is version 2 without the score prior's flag.
  const std::int64_t version = meta.dim() == 1 && meta.size(0) > 0 ? meta[0].item<std::int64_t>() : -1;
  if (!((version == 1 && meta.size(0) == 12) || (version == kCheckpointVersion && meta.size(0) == 13)))
    throw Error(file.string() + ": a gnn policy checkpoint of another version");
  auto m = [&](int i) { return static_cast<int>(meta[i].item<std::int64_t>()); };
  if (m(7) != kObservationFeatures || m(8) != kObjectFeatures || m(9) != kActionFeatures || m(10) != kStateFeatures ||
      m(11) != kGoalScalars)
    throw Error(file.string() + ": made for another node-feature layout (observation/object/action/state/goal " +
                std::to_string(m(7)) + "/" + std::to_string(m(8)) + "/" + std::to_string(m(9)) + "/" +
                std::to_string(m(10)) + "/" + std::to_string(m(11)) + ", this build reads " +
                std::to_string(kObservationFeatures) + "/" + std::to_string(kObjectFeatures) + "/" +
                std::to_string(kActionFeatures) + "/" + std::to_string(kStateFeatures) + "/" +
                std::to_string(kGoalScalars) + ")");
  NetShape s;
  s.goal_embedding = m(1);
  s.hidden = m(2);
  s.layers = m(3);
  s.heads = m(4);
  s.decoder_layers = m(5);
  s.cross_layer = m(6) != 0;
  s.score_prior = version >= 2 && m(12) != 0;
  PolicyNet net(s, 0);
  // What the recorded shape implies, before the archive's tensors replace the fresh ones.
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> want;
  for (const auto& p : net.impl_->net->named_parameters()) want.emplace_back(p.key(), p.value().sizes().vec());
  try {
    net.impl_->net->load(archive);
  } catch (const c10::Error& e) {
    throw Error(file.string() + ": its weights do not fit its recorded shape (" + describe(s) +
                "): " + e.what_without_backtrace());
  }
  // A tensor of another size would otherwise surface as a matrix-size error mid-episode.
  const auto params = net.impl_->net->named_parameters();
  for (const auto& [key, sizes] : want)
    if (!params.contains(key) || params[key].sizes().vec() != sizes)
      throw Error(file.string() + ": its weights do not fit its recorded shape (" + describe(s) + "; " + key + ")");
  net.impl_->net->eval();
  return net;
}

PolicyNet PolicyNet::average(const std::vector<std::filesystem::path>& files) {
  if (files.empty()) throw Error("gnn policy: no checkpoints to average");
  PolicyNet mean = load(files.front());
  const std::string shape = describe(mean.shape());
  torch::NoGradGuard no_grad;
  auto sum = mean.impl_->net->named_parameters();
  for (size_t i = 1; i < files.size(); ++i) {
    const PolicyNet other = load(files[i]);
    if (describe(other.shape()) != shape)
      throw Error(files[i].string() + ": a policy of shape " + describe(other.shape()) + ", not " + shape + " as " +
                  files.front().string() + "; only checkpoints of one shape can be averaged");
    const auto add = other.impl_->net->named_parameters();
    for (auto& p : sum) p.value().add_(add[p.key()]);
  }
  for (auto& p : sum) p.value().div_(static_cast<double>(files.size()));
  return mean;
}

PolicyOutput PolicyNet::evaluate(const PolicyGraph& graph) const {
  c10::InferenceMode inference;  // no autograd bookkeeping at all (cheaper than NoGradGuard)
  PolicyOutput out;
  if (graph.actions == 0) return out;
  const Batch b = collate({&graph}, impl_->shape.goal_embedding, impl_->shape.score_prior);
  auto [log_p, value] = impl_->net->forward(b);
  const Tensor p = log_p.exp().contiguous();
  out.probabilities.assign(p.data_ptr<float>(), p.data_ptr<float>() + graph.actions);
  out.value = value[0].item<float>();
  return out;
}

namespace {

// Soft cross-entropy to the expert and the value error.
std::pair<Tensor, Tensor> imitation_terms(PolicyModule& net, const std::vector<const Sample*>& batch, int goal_width,
                                          Tensor* entropy = nullptr) {
  const Batch b = collate(graphs_of(batch), goal_width, net->shape.score_prior);
  auto [log_p, value] = net->forward(b);
  const Tensor ce = -(expert_rows(batch) * log_p).sum() / static_cast<double>(batch.size());
  const Tensor v = (value - column(batch, &Sample::ret)).pow(2).mean();
  if (entropy) *entropy = mean_entropy(log_p, b);
  return {ce, v};
}

}  // namespace

std::vector<std::pair<std::string, double>> PolicyNet::gradient_norms(const std::vector<const Sample*>& samples) {
  impl_->net->zero_grad();
  auto [ce, v] = imitation_terms(impl_->net, samples, impl_->shape.goal_embedding);
  (ce + v).backward();
  std::vector<std::pair<std::string, double>> out;
  for (const auto& p : impl_->net->named_parameters())
    out.emplace_back(p.key(), p.value().grad().defined() ? p.value().grad().norm().item<double>() : 0.0);
  impl_->net->zero_grad();
  return out;
}

struct PolicyOptimizer::Impl {
  PolicyNet* net = nullptr;
  std::unique_ptr<torch::optim::Adam> adam;
};

PolicyOptimizer::PolicyOptimizer(PolicyNet& net, double learning_rate) : impl_(std::make_unique<Impl>()) {
  impl_->net = &net;
  impl_->adam = std::make_unique<torch::optim::Adam>(net.impl_->net->parameters(),
                                                     torch::optim::AdamOptions(learning_rate));
}
PolicyOptimizer::~PolicyOptimizer() = default;

void PolicyOptimizer::set_learning_rate(double lr) {
  for (auto& group : impl_->adam->param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
}

Losses PolicyOptimizer::imitation_step(const std::vector<const Sample*>& batch, double value_coefficient) {
  PolicyModule& net = impl_->net->impl_->net;
  net->train();
  impl_->adam->zero_grad();
  Tensor entropy;
  auto [ce, v] = imitation_terms(net, batch, impl_->net->shape().goal_embedding, &entropy);
  (ce + value_coefficient * v).backward();
  torch::nn::utils::clip_grad_norm_(net->parameters(), 1.0);
  impl_->adam->step();
  Losses l;
  l.policy = ce.item<double>();
  l.value = v.item<double>();
  l.entropy = entropy.item<double>();
  return l;
}

Losses PolicyOptimizer::imitation_loss(const std::vector<const Sample*>& batch, double value_coefficient) const {
  (void)value_coefficient;
  torch::NoGradGuard no_grad;
  Tensor entropy;
  auto [ce, v] = imitation_terms(impl_->net->impl_->net, batch, impl_->net->shape().goal_embedding, &entropy);
  Losses l;
  l.policy = ce.item<double>();
  l.value = v.item<double>();
  l.entropy = entropy.item<double>();
  return l;
}

Losses PolicyOptimizer::ppo_step(const std::vector<const Sample*>& batch, const PpoOptions& o) {
  PolicyModule& net = impl_->net->impl_->net;
  net->train();
  impl_->adam->zero_grad();
  const Batch b = collate(graphs_of(batch), impl_->net->shape().goal_embedding, impl_->net->shape().score_prior);
  auto [log_p, value] = net->forward(b);
  std::vector<std::int64_t> rows;
  for (size_t i = 0; i < batch.size(); ++i) {
    if (batch[i]->action < 0 || batch[i]->action >= batch[i]->graph.actions)
      throw Error("gnn policy: a PPO sample whose action " + std::to_string(batch[i]->action) + " is not one of its " +
                  std::to_string(batch[i]->graph.actions) + " action nodes");
    rows.push_back(b.act_offset[i] + batch[i]->action);
  }
  const Tensor new_logp = log_p.index_select(0, torch::tensor(rows, torch::kLong));
  Tensor adv = column(batch, &Sample::advantage);
  if (batch.size() > 1) adv = (adv - adv.mean()) / (adv.std() + 1e-8);
  const Tensor ratio = torch::exp(new_logp - column(batch, &Sample::log_prob));
  const Tensor surrogate = torch::min(ratio * adv, torch::clamp(ratio, 1.0 - o.clip, 1.0 + o.clip) * adv).mean();
  const Tensor v = (value - column(batch, &Sample::ret)).pow(2).mean();
  const Tensor entropy = mean_entropy(log_p, b);
  (-surrogate + o.value_coefficient * v - o.entropy_coefficient * entropy).backward();
  torch::nn::utils::clip_grad_norm_(net->parameters(), o.max_grad_norm);
  impl_->adam->step();
  Losses l;
  l.policy = -surrogate.item<double>();
  l.value = v.item<double>();
  l.entropy = entropy.item<double>();
  l.clip_fraction = ((ratio - 1.0).abs() > o.clip).to(torch::kFloat).mean().item<double>();
  return l;
}

void PolicyOptimizer::save_state(const std::filesystem::path& file) const {
  torch::serialize::OutputArchive archive;
  impl_->adam->save(archive);
  save_archive(archive, file);
}

void PolicyOptimizer::load_state(const std::filesystem::path& file) {
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(file.string());
    impl_->adam->load(archive);
  } catch (const c10::Error& e) {
    throw Error(file.string() + ": cannot read the optimiser state: " + e.what_without_backtrace());
  }
}

}  // namespace qnav::gnn

namespace qnav::gnn {
void set_torch_threads(int threads) { torch::set_num_threads(std::max(1, threads)); }
}  // namespace qnav::gnn
