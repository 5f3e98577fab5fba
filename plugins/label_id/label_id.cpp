// label_encoder "label_id": c^obj as a one-hot vector over a closed vocabulary. It is the
// encoder of the "YOLOE -> Mask R-CNN" ablation, where the open-vocabulary semantic
// embedding gives way to a closed-set class label: two labels are either the same class
// (cosine 1) or unrelated (cosine 0), with no notion of "armchair is like sofa".
#include <algorithm>
#include <cctype>
#include <unordered_map>

#include "qnav/config/params.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/types/label.hpp"
#include "qnav/stages/encoders.hpp"

namespace {

struct LabelIdOptions {
  // A built-in vocabulary, or "custom" for the list in `labels`.
  std::string vocabulary = "coco80";
  // What a label outside the vocabulary becomes: "error" (throws) or "zero" (all zeros).
  std::string unknown = "error";
};


class LabelId final : public qnav::LabelEncoder {
 public:
  static qnav::ParamList parameters() {
    const LabelIdOptions d;
    return {
        qnav::param<std::string>("vocabulary", d.vocabulary,
                                 "closed vocabulary: coco80 (the 80 COCO classes in id order) or custom (`labels`)")
            .one_of({"coco80", "custom"}),
        qnav::param<std::vector<std::string>>("labels", {}, "the class names of a custom vocabulary, in one-hot order"),
        qnav::param<std::string>("unknown", d.unknown, "a label outside the vocabulary: error, or a zero vector")
            .one_of({"error", "zero"}),
    };
  }

  LabelId(const qnav::Params& p, const qnav::PluginContext&)
      : key_path_(p.key_path()),
        vocabulary_name_(p.get<std::string>("vocabulary")),
        unknown_is_error_(p.get<std::string>("unknown") == "error") {
    const auto& labels = p.get<std::vector<std::string>>("labels");
    if (vocabulary_name_ == "custom" && labels.empty())
      throw qnav::ConfigError(key_path_ + ".labels: vocabulary \"custom\" needs a non-empty list of class names");
    if (vocabulary_name_ != "custom" && !labels.empty())
      throw qnav::ConfigError(key_path_ + ".labels: a list is given but vocabulary is \"" + vocabulary_name_ +
                              "\"; set vocabulary: custom to use it");
    const std::vector<std::string>& names = vocabulary_name_ == "custom" ? labels : qnav::coco80_labels();
    for (size_t i = 0; i < names.size(); ++i) {
      const std::string key = qnav::normalized_label(names[i]);
      if (key.empty()) throw qnav::ConfigError(key_path_ + ".labels[" + std::to_string(i) + "]: empty class name");
      if (!index_.emplace(key, static_cast<int>(i)).second)
        throw qnav::ConfigError(key_path_ + ".labels[" + std::to_string(i) + "]: \"" + names[i] + "\" repeats class " +
                                std::to_string(index_.at(key)));
      names_.push_back(key);
    }
  }

  std::vector<float> encode(const std::string& label) override {
    std::vector<float> e(names_.size(), 0.0f);
    const auto it = index_.find(qnav::normalized_label(label));
    if (it != index_.end()) {
      e[static_cast<size_t>(it->second)] = 1.0f;
    } else if (unknown_is_error_) {
      const std::string guess = qnav::closest_match(qnav::normalized_label(label), names_);
      throw qnav::Error(key_path_ + " (label_id): label \"" + label + "\" is not in vocabulary " + vocabulary_name_ +
                        " (" + std::to_string(names_.size()) + " classes)" +
                        (guess.empty() ? std::string() : "; did you mean \"" + guess + "\"?") +
                        "; set unknown: zero to encode such labels as zero vectors");
    }
    return e;
  }

 private:
  std::string key_path_;
  std::string vocabulary_name_;
  bool unknown_is_error_;
  std::vector<std::string> names_;
  std::unordered_map<std::string, int> index_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::LabelEncoder, LabelId, "label_id", "one-hot class id over a closed vocabulary (COCO-80)")
