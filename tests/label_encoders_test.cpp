// The label encoders that give c^obj: "wordnet" (WordNet 3.0 similarity to household anchor
// words, read from Debian's wordnet-base) and "label_id" (one-hot over a closed vocabulary).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/encoders.hpp"

using namespace qnav;

namespace {

PluginRegistry& product_registry() {
  static PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  return reg;
}

std::unique_ptr<LabelEncoder> make_encoder(const std::string& type, const std::string& extra = "") {
  const Config c = Config::parse("e: {type: " + type + extra + "}\n", "inline.yaml");
  return product_registry().create<LabelEncoder>(c.stage("e"), Settings{});
}

double dot(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  return std::inner_product(a.begin(), a.end(), b.begin(), 0.0);
}

double norm(const std::vector<float>& a) { return std::sqrt(dot(a, a)); }

// What a constructor throws, or "" if it throws nothing.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

class WordNet : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { encoder_ = make_encoder("wordnet").release(); }
  static void TearDownTestSuite() {
    delete encoder_;
    encoder_ = nullptr;
  }
  static double cos(const std::string& a, const std::string& b) {
    return dot(encoder_->encode(a), encoder_->encode(b));
  }
  static LabelEncoder* encoder_;
};
LabelEncoder* WordNet::encoder_ = nullptr;

TEST_F(WordNet, RelatedCategoriesPointTheSameWay) {
  EXPECT_GT(cos("armchair", "sofa"), cos("armchair", "sink") + 0.4);
  EXPECT_GT(cos("armchair", "sofa"), 0.85);
  EXPECT_GT(cos("sink", "toilet"), cos("sink", "sofa"));
  EXPECT_GT(cos("refrigerator", "oven"), cos("refrigerator", "armchair"));
  EXPECT_NEAR(cos("chair", "chair"), 1.0, 1e-5);
}

TEST_F(WordNet, MultiWordLabelsTryTheCompoundThenTheHeadNoun) {
  // floor_lamp is a WordNet compound; it lies near "lamp" and away from the bathroom.
  EXPECT_GT(cos("floor lamp", "lamp"), 0.85);
  EXPECT_GT(cos("floor lamp", "lamp"), cos("floor lamp", "sink") + 0.4);
  // "bathroom sink" is not in WordNet: its head noun "sink" stands in.
  EXPECT_EQ(encoder_->encode("bathroom sink"), encoder_->encode("sink"));
  // "coffee table" is a compound of its own, near but not equal to "table".
  EXPECT_NE(encoder_->encode("coffee table"), encoder_->encode("table"));
  EXPECT_GT(cos("coffee table", "dining table"), 0.8);
}

// Every category the simulator labels objects with has an embedding; "nightstand", which WordNet
// 3.0 lacks, goes through the synonyms table to the bedside sense of "stand".
TEST_F(WordNet, EverySimulatorCategoryEmbeds) {
  for (const char* c : {"rug", "pendant lamp", "lamp", "nightstand", "bed", "sofa", "armchair", "chair", "desk", "table",
                        "bookcase", "wardrobe", "cabinet", "refrigerator", "oven", "washing machine", "sink", "toilet",
                        "bathtub", "tv", "piano", "plant", "computer", "vase", "clock", "radiator", "aquarium",
                        "printer", "coffee machine"})
    EXPECT_NEAR(norm(encoder_->encode(c)), 1.0, 1e-5) << c;
  EXPECT_GT(cos("nightstand", "table"), cos("nightstand", "sink"));
}

TEST(WordNetParams, SynonymsAreCheckedAndUsed) {
  auto e = make_encoder("wordnet", ", synonyms: ['settee=sofa']");
  EXPECT_EQ(e->encode("settee"), e->encode("sofa"));
  const std::string bad = error_of([] { make_encoder("wordnet", ", synonyms: [settee]"); });
  EXPECT_NE(bad.find("synonyms[0]"), std::string::npos) << bad;
  EXPECT_NE(bad.find("is not 'label=lemma'"), std::string::npos) << bad;
}

TEST_F(WordNet, LabelsAreNormalisedAndInflectionsReduced) {
  EXPECT_EQ(encoder_->encode("  Floor   LAMP "), encoder_->encode("floor lamp"));
  EXPECT_EQ(encoder_->encode("floor_lamp"), encoder_->encode("floor lamp"));
  EXPECT_EQ(encoder_->encode("chairs"), encoder_->encode("chair"));
  EXPECT_EQ(encoder_->encode("shelves"), encoder_->encode("shelf"));  // noun.exc
}

TEST_F(WordNet, KnownLabelsAreUnitVectorsAndUnknownOnesZero) {
  const std::vector<float> sofa = encoder_->encode("sofa");
  EXPECT_GE(sofa.size(), 32u);
  EXPECT_LE(sofa.size(), 64u);
  EXPECT_NEAR(norm(sofa), 1.0, 1e-5);
  const std::vector<float> unknown = encoder_->encode("qzxvbl");
  ASSERT_EQ(unknown.size(), sofa.size());
  EXPECT_EQ(norm(unknown), 0.0);
  EXPECT_EQ(norm(encoder_->encode("")), 0.0);
  // Asked again (the cache), still zeros and no crash.
  EXPECT_EQ(norm(encoder_->encode("qzxvbl")), 0.0);
}

TEST(WordNetParams, AnchorsSimilarityAndCacheAreConfigurable) {
  auto two = make_encoder("wordnet", ", anchors: [chair.n.01, sink], similarity: path, cache: false");
  const std::vector<float> e = two->encode("armchair");
  ASSERT_EQ(e.size(), 2u);
  EXPECT_GT(e[0], e[1]);
  EXPECT_NEAR(norm(e), 1.0, 1e-5);
  EXPECT_EQ(two->encode("armchair"), e);
  auto wup = make_encoder("wordnet", ", anchors: [chair.n.01, sink]");
  EXPECT_NE(wup->encode("armchair"), e);
}

TEST(WordNetParams, ErrorsNameTheKeyAndTheValue) {
  const std::string dir = error_of([] { make_encoder("wordnet", ", wordnet_dir: /nonexistent/wn"); });
  EXPECT_NE(dir.find("e.wordnet_dir"), std::string::npos) << dir;
  EXPECT_NE(dir.find("/nonexistent/wn"), std::string::npos) << dir;
  EXPECT_NE(dir.find("wordnet-base"), std::string::npos) << dir;

  const std::string word = error_of([] { make_encoder("wordnet", ", anchors: [chair, qzxvbl]"); });
  EXPECT_NE(word.find("e.anchors[1]"), std::string::npos) << word;
  EXPECT_NE(word.find("qzxvbl"), std::string::npos) << word;

  const std::string sense = error_of([] { make_encoder("wordnet", ", anchors: [sofa.n.7]"); });
  EXPECT_NE(sense.find("e.anchors[0]"), std::string::npos) << sense;
  EXPECT_NE(sense.find("1 noun sense"), std::string::npos) << sense;

  const std::string sim = error_of([] { make_encoder("wordnet", ", similarity: lin"); });
  EXPECT_NE(sim.find("e.similarity"), std::string::npos) << sim;
  EXPECT_NE(sim.find("lin"), std::string::npos) << sim;
}

TEST(LabelId, Coco80OneHotPositions) {
  auto enc = make_encoder("label_id");
  const std::vector<float> person = enc->encode("person");
  ASSERT_EQ(person.size(), 80u);
  auto hot = [&](const std::string& label) {
    const std::vector<float> e = enc->encode(label);
    EXPECT_NEAR(norm(e), 1.0, 1e-6) << label;
    return static_cast<int>(std::max_element(e.begin(), e.end()) - e.begin());
  };
  EXPECT_EQ(hot("person"), 0);
  EXPECT_EQ(hot("chair"), 56);
  EXPECT_EQ(hot("couch"), 57);
  EXPECT_EQ(hot("potted plant"), 58);
  EXPECT_EQ(hot("bed"), 59);
  EXPECT_EQ(hot("dining table"), 60);
  EXPECT_EQ(hot("toilet"), 61);
  EXPECT_EQ(hot("tv"), 62);
  EXPECT_EQ(hot("toothbrush"), 79);
  EXPECT_EQ(hot(" Dining_Table"), 60);
  EXPECT_EQ(dot(enc->encode("chair"), enc->encode("couch")), 0.0);
}

TEST(LabelId, UnknownLabelIsAnErrorNamingLabelAndVocabularyOrZeros) {
  auto strict = make_encoder("label_id");
  const std::string msg = error_of([&] { strict->encode("sofa"); });
  EXPECT_NE(msg.find("\"sofa\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("coco80"), std::string::npos) << msg;
  EXPECT_NE(msg.find("e "), std::string::npos) << msg;

  auto lenient = make_encoder("label_id", ", unknown: zero");
  const std::vector<float> z = lenient->encode("sofa");
  ASSERT_EQ(z.size(), 80u);
  EXPECT_EQ(norm(z), 0.0);
}

TEST(LabelId, CustomVocabulary) {
  auto enc = make_encoder("label_id", ", vocabulary: custom, labels: [armchair, sofa, floor lamp]");
  EXPECT_EQ(enc->encode("floor lamp"), (std::vector<float>{0, 0, 1}));
  const std::string msg = error_of([&] { enc->encode("sink"); });
  EXPECT_NE(msg.find("\"sink\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("custom"), std::string::npos) << msg;

  const std::string none = error_of([] { make_encoder("label_id", ", vocabulary: custom"); });
  EXPECT_NE(none.find("e.labels"), std::string::npos) << none;
  const std::string twice = error_of([] { make_encoder("label_id", ", vocabulary: custom, labels: [a, b, A]"); });
  EXPECT_NE(twice.find("e.labels[2]"), std::string::npos) << twice;
  const std::string stray = error_of([] { make_encoder("label_id", ", labels: [a]"); });
  EXPECT_NE(stray.find("vocabulary: custom"), std::string::npos) << stray;
  const std::string bad = error_of([] { make_encoder("label_id", ", vocabulary: coco91"); });
  EXPECT_NE(bad.find("e.vocabulary"), std::string::npos) << bad;
  EXPECT_NE(bad.find("coco91"), std::string::npos) << bad;
}

}  // namespace
