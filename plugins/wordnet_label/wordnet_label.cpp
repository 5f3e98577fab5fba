// label_encoder "wordnet": c^obj from WordNet 3.0 instead of the paper's CLIP text encoder
// (no CLIP weights ship in any package we can reach). A label becomes its similarity to
// each word of a fixed anchor vocabulary of household objects, L2-normalised, so labels of
// related categories point the same way: "armchair" lies near "sofa" and far from "sink".
//
// Label rules (docs/perception_encoders.md): lower-cased, trimmed, inner blanks collapsed;
// a multi-word label tries the WordNet compound first ("floor lamp" -> floor_lamp), then its
// head noun (the last word); each try goes through WordNet's noun morphology. Of the senses
// found, those under physical_entity.n.01 are kept when there are any (a detector names
// things, not "table" as rows of data). A label WordNet does not know gets a zero vector,
// reported once per label on stderr.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <unordered_map>

#include "qnav/plugin/register.hpp"
#include "qnav/types/label.hpp"
#include "qnav/stages/encoders.hpp"
#include "wordnet.hpp"

namespace {

using qnav::wordnet::NounDatabase;
using qnav::wordnet::SynsetId;

// One dimension per anchor. "lemma.n.N" pins WordNet's N-th noun sense (most frequent
// first), so that "plant" means the organism, not the factory; a bare lemma would take the
// best of all its senses. Grouped by what an indoor detector meets.
// Category names of the simulator that WordNet 3.0 does not list ("nightstand" is there only
// as the bedside sense of "stand").
const std::vector<std::string> kSynonyms = {"nightstand=stand.n.04"};

const std::vector<std::string> kHouseholdAnchors = {
    // seating and sleeping
    "seat.n.03", "chair.n.01", "sofa.n.01", "stool.n.01", "bench.n.01", "bed.n.01",
    // tables and storage furniture
    "table.n.02", "desk.n.01", "cabinet.n.01", "shelf.n.01", "bookcase.n.01", "wardrobe.n.01", "chest_of_drawers.n.01",
    // containers
    "container.n.01", "box.n.01", "bin.n.01", "bag.n.01", "bottle.n.01", "cup.n.01", "dish.n.01", "vase.n.01",
    // light
    "lamp.n.02", "light.n.02", "candle.n.01",
    // plants
    "plant.n.02", "flower.n.01",
    // appliances and electronics
    "home_appliance.n.01", "refrigerator.n.01", "oven.n.01", "stove.n.01", "microwave.n.02", "dishwasher.n.01",
    "washer.n.03", "television_receiver.n.01", "computer.n.01", "telephone.n.01", "clock.n.01", "fan.n.01",
    "radiator.n.02",
    // bathroom
    "sink.n.01", "toilet.n.02", "bathtub.n.01", "shower.n.01", "mirror.n.01", "towel.n.01",
    // textiles
    "pillow.n.01", "blanket.n.01", "curtain.n.01", "rug.n.01", "clothing.n.01",
    // the building
    "door.n.01", "window.n.01", "stairs.n.01", "fireplace.n.01",
    // everything else a room holds
    "painting.n.01", "book.n.02", "toy.n.01", "person.n.01"};

// Every noun shares the root entity.n.01, so raw Wu-Palmer values lie in about [0.3, 1] and
// the raw vectors of any two labels have cosine > 0.9; the 6th power spreads them
// (cos(armchair, sink): 0.96 raw, 0.18). Path similarity 1 / (1 + hops) already falls fast
// with distance and is used as it is (its 6th power leaves armchair-sofa at 0.02).
constexpr double kWupSharpness = 6.0;
constexpr double kPathSharpness = 1.0;

struct WordNetLabelOptions {
  // Debian's wordnet-base puts WordNet 3.0's database files here.
  std::string wordnet_dir = "/usr/share/wordnet";
  // "wup" (Wu-Palmer) or "path" (inverse shortest path length).
  std::string similarity = "wup";
  // Each similarity s becomes s^sharpness before normalising; 0 picks the similarity's own
  // (kWupSharpness, kPathSharpness).
  double sharpness = 0.0;
  // Remember each label's embedding (a detector repeats a few labels all episode long).
  bool cache = true;
};


class WordNetLabel final : public qnav::LabelEncoder {
 public:
  static qnav::ParamList parameters() {
    const WordNetLabelOptions d;
    return {
        qnav::param<std::string>("wordnet_dir", d.wordnet_dir,
                                 "folder with WordNet 3.0's index.noun, data.noun, noun.exc (Debian: wordnet-base)"),
        qnav::param<std::vector<std::string>>("anchors", {},
                                              "anchor words, one dimension each ('lemma' or 'lemma.n.N'); "
                                              "empty = the built-in household list"),
        qnav::param<std::string>("similarity", d.similarity, "WordNet similarity of a label to each anchor")
            .one_of({"wup", "path"}),
        qnav::param<double>("sharpness", d.sharpness,
                            "exponent on each similarity before normalising (0 = 6 for wup, 1 for path)")
            .range(0.0, 64.0),
        qnav::param<bool>("cache", d.cache, "remember each label's embedding"),
        qnav::param<std::vector<std::string>>("synonyms", kSynonyms,
                                              "labels WordNet 3.0 lacks, as 'label=lemma' or 'label=lemma.n.N'"),
    };
  }

  WordNetLabel(const qnav::Params& p, const qnav::PluginContext&)
      : key_path_(p.key_path()),
        wup_(p.get<std::string>("similarity") == "wup"),
        sharpness_(p.get_double("sharpness") > 0.0 ? p.get_double("sharpness")
                   : wup_                          ? kWupSharpness
                                                   : kPathSharpness),
        cache_enabled_(p.get<bool>("cache")) {
    const std::string& dir = p.get<std::string>("wordnet_dir");
    try {
      db_ = std::make_unique<NounDatabase>(dir);
    } catch (const qnav::Error& e) {
      throw qnav::ConfigError(key_path_ + ".wordnet_dir: " + e.what());
    }
    const auto& listed = p.get<std::vector<std::string>>("anchors");
    const std::vector<std::string>& anchors = listed.empty() ? kHouseholdAnchors : listed;
    for (size_t i = 0; i < anchors.size(); ++i) anchors_.push_back(anchor_senses(anchors[i], i, !listed.empty()));
    const auto& synonyms = p.get<std::vector<std::string>>("synonyms");
    for (size_t i = 0; i < synonyms.size(); ++i) {
      const size_t eq = synonyms[i].find('=');
      const std::string where = key_path_ + ".synonyms[" + std::to_string(i) + "]";
      if (eq == std::string::npos || eq == 0 || eq + 1 == synonyms[i].size())
        throw qnav::ConfigError(where + ": \"" + synonyms[i] + "\" is not 'label=lemma' (e.g. nightstand=stand.n.04)");
      synonyms_[qnav::normalized_label(synonyms[i].substr(0, eq))] = entry_senses(synonyms[i].substr(eq + 1), where);
    }
    const auto& physical = db_->senses("physical_entity");
    if (!physical.empty()) physical_ = physical.front();
  }

  std::vector<float> encode(const std::string& label) override {
    if (cache_enabled_) {
      if (const auto it = cache_.find(label); it != cache_.end()) return it->second;
    }
    std::vector<float> e = embed(label);
    if (cache_enabled_) cache_.emplace(label, e);
    return e;
  }

 private:
  // The synsets of one anchor entry; errors name the key, the entry and its value.
  std::vector<SynsetId> anchor_senses(const std::string& entry, size_t i, bool from_config) const {
    return entry_senses(entry, from_config ? key_path_ + ".anchors[" + std::to_string(i) + "]"
                                           : "the built-in anchor \"" + entry + "\"");
  }
  // The synsets of a 'lemma' or 'lemma.n.N' entry; errors name `where`.
  std::vector<SynsetId> entry_senses(const std::string& entry, const std::string& where) const {
    std::string lemma = entry;
    int sense = 0;
    if (const size_t dot = entry.find(".n."); dot != std::string::npos) {
      lemma = entry.substr(0, dot);
      const std::string number = entry.substr(dot + 3);
      sense = number.empty() || number.find_first_not_of("0123456789") != std::string::npos ? -1 : std::stoi(number);
      if (sense <= 0)
        throw qnav::ConfigError(where + ": \"" + entry + "\" is neither 'lemma' nor 'lemma.n.N' with N >= 1");
    }
    std::string key = qnav::normalized_label(lemma);
    std::replace(key.begin(), key.end(), ' ', '_');
    const auto& senses = db_->senses(key);
    if (senses.empty())
      throw qnav::ConfigError(where + ": \"" + entry + "\" is not a noun in the WordNet database at " +
                              db_->folder().string());
    if (sense == 0) return senses;
    if (sense > static_cast<int>(senses.size()))
      throw qnav::ConfigError(where + ": \"" + entry + "\" asks for sense " + std::to_string(sense) + " but \"" + key +
                              "\" has " + std::to_string(senses.size()) + " noun sense(s)");
    return {senses[sense - 1]};
  }

  // The label's senses by the rules in the file comment.
  std::vector<SynsetId> label_senses(const std::string& label) const {
    const std::string words = qnav::normalized_label(label);
    if (words.empty()) return {};
    if (const auto it = synonyms_.find(words); it != synonyms_.end()) return it->second;
    std::string compound = words;
    std::replace(compound.begin(), compound.end(), ' ', '_');
    std::vector<SynsetId> senses = db_->lookup(compound);
    if (senses.empty() && compound != words) senses = db_->lookup(words.substr(words.rfind(' ') + 1));
    if (physical_) {
      std::vector<SynsetId> things;
      for (SynsetId s : senses)
        if (db_->is_a(s, *physical_)) things.push_back(s);
      if (!things.empty()) senses.swap(things);
    }
    return senses;
  }

  std::vector<float> embed(const std::string& label) {
    std::vector<float> e(anchors_.size(), 0.0f);
    const std::vector<SynsetId> senses = label_senses(label);
    if (senses.empty()) {
      if (unknown_.insert(label).second)
        std::cerr << "qnav: " << key_path_ << " (wordnet): label \"" << label << "\" is not a noun in WordNet "
                  << db_->folder().string() << "; its c^obj is a zero vector\n";
      return e;
    }
    double norm2 = 0.0;
    for (size_t i = 0; i < anchors_.size(); ++i) {
      double best = 0.0;
      for (SynsetId s : senses)
        for (SynsetId a : anchors_[i]) best = std::max(best, wup_ ? db_->wup(s, a) : db_->path(s, a));
      const double v = std::pow(best, sharpness_);
      e[i] = static_cast<float>(v);
      norm2 += v * v;
    }
    if (norm2 > 0.0)
      for (float& x : e) x = static_cast<float>(x / std::sqrt(norm2));
    return e;
  }

  std::string key_path_;
  bool wup_;
  double sharpness_;
  bool cache_enabled_;
  std::unique_ptr<NounDatabase> db_;
  std::vector<std::vector<SynsetId>> anchors_;
  std::optional<SynsetId> physical_;
  std::unordered_map<std::string, std::vector<float>> cache_;
  std::unordered_map<std::string, std::vector<SynsetId>> synonyms_;  // normalised label -> senses
  std::set<std::string> unknown_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::LabelEncoder, WordNetLabel, "wordnet",
                     "WordNet 3.0 similarity of a label to household anchor words (CLIP text stand-in)")
