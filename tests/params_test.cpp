// Parameter validation: types, ranges, choices, unknown keys, defaults, messages.
#include <gtest/gtest.h>

#include "qnav/config/config.hpp"
#include "qnav/config/params.hpp"

using namespace qnav;

namespace {

const ParamList& specs() {
  static const ParamList s = {
      param<int>("count", 3, "an int").range(1, 10),
      param<double>("ratio", 0.5, "a double").range(0.0, 1.0),
      param<bool>("flag", false, "a bool"),
      param<std::string>("mode", "a", "a choice").one_of({"a", "b"}),
      param<std::vector<double>>("weights", std::vector<double>{1.0}, "a list").at_least(0),
      param<std::vector<std::string>>("names", std::vector<std::string>{}, "names"),
      required_param<double>("needed", "must be set"),
  };
  return s;
}

// Validates `yaml` (the map at key `stage` of a file "t.yaml") and returns the error text.
std::string error_of(const std::string& yaml) {
  const Config cfg = Config::parse(yaml, "t.yaml");
  try {
    validate_params(cfg.at("stage"), specs(), "stage", cfg.origins());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Params, DefaultsFillMissingKeys) {
  const Config cfg = Config::parse("stage: {needed: 2.5, count: 4}\n", "t.yaml");
  const Params p = validate_params(cfg.at("stage"), specs(), "stage", cfg.origins());
  EXPECT_EQ(p.get<std::int64_t>("count"), 4);
  EXPECT_EQ(p.get_int("count"), 4);
  EXPECT_DOUBLE_EQ(p.get_double("ratio"), 0.5);
  EXPECT_FALSE(p.get<bool>("flag"));
  EXPECT_EQ(p.get<std::string>("mode"), "a");
  EXPECT_EQ(p.get<std::vector<double>>("weights"), std::vector<double>{1.0});
  EXPECT_DOUBLE_EQ(p.get_double("needed"), 2.5);
  EXPECT_THROW(p.get<double>("count"), Error);   // wrong C++ type is a programming error
  EXPECT_THROW(p.get<double>("absent"), Error);  // undeclared name too
}

TEST(Params, IntegersAreAcceptedWhereNumbersAreExpected) {
  const Config cfg = Config::parse("stage: {needed: 2, ratio: 1}\n", "t.yaml");
  const Params p = validate_params(cfg.at("stage"), specs(), "stage", cfg.origins());
  EXPECT_DOUBLE_EQ(p.get_double("ratio"), 1.0);
}

TEST(Params, UnknownKeySuggestsTheClosest) {
  const std::string msg = error_of("stage:\n  needed: 1\n  cuont: 2\n");
  EXPECT_NE(msg.find("t.yaml:3: stage.cuont: unknown key (did you mean 'count'?)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("valid keys: count, ratio"), std::string::npos) << msg;
}

TEST(Params, WrongTypesNameKeyAndValue) {
  EXPECT_NE(error_of("stage: {needed: 1, count: many}\n").find("stage.count: value \"many\" is not an integer"),
            std::string::npos);
  EXPECT_NE(error_of("stage: {needed: 1, count: 2.5}\n").find("value \"2.5\" is not an integer"), std::string::npos);
  EXPECT_NE(error_of("stage: {needed: 1, ratio: x}\n").find("stage.ratio: value \"x\" is not a number"),
            std::string::npos);
  EXPECT_NE(error_of("stage: {needed: 1, ratio: .nan}\n").find("NaN"), std::string::npos);
  EXPECT_NE(error_of("stage: {needed: 1, flag: 3}\n").find("stage.flag: value \"3\" is not a boolean"),
            std::string::npos);
  EXPECT_NE(error_of("stage: {needed: 1, weights: 3}\n").find("stage.weights: expected a list of double"),
            std::string::npos);
  EXPECT_NE(error_of("stage: {needed: 1, weights: [1, y]}\n").find("stage.weights[1]: value \"y\" is not a number"),
            std::string::npos);
  EXPECT_NE(error_of("stage: {needed: 1, mode: [a]}\n").find("stage.mode: expected a string, got [a]"),
            std::string::npos);
  EXPECT_NE(error_of("stage: 5\n").find("stage: expected a map of parameters"), std::string::npos);
}

TEST(Params, OutOfRangeAndChoices) {
  std::string msg = error_of("stage:\n  needed: 1\n  count: 11\n");
  EXPECT_NE(msg.find("t.yaml:3: stage.count: value \"11\" is out of range [1, 10]"), std::string::npos) << msg;
  EXPECT_NE(error_of("stage: {needed: 1, ratio: -0.1}\n").find("out of range [0, 1]"), std::string::npos);
  EXPECT_NE(error_of("stage: {needed: 1, weights: [1, -1]}\n").find("stage.weights[1]: value \"-1\" is out of range >= 0"),
            std::string::npos);
  EXPECT_NE(error_of("stage: {needed: 1, mode: c}\n").find("stage.mode: value \"c\" is not one of: a, b"),
            std::string::npos);
}

TEST(Params, IntsMustFitThirtyTwoBits) {
  EXPECT_NE(error_of("stage: {needed: 1, count: 3000000000}\n").find("out of range"), std::string::npos);
  const ParamList wide = {param<int>("n", 0, "an int").at_least(0)};
  const Config cfg = Config::parse("s: {n: 3000000000}\n", "t.yaml");
  try {
    validate_params(cfg.at("s"), wide, "s", cfg.origins());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("s.n: value \"3000000000\" does not fit a 32-bit integer"), std::string::npos)
        << e.what();
  }
}

TEST(Params, RequiredKeyMissing) {
  const std::string msg = error_of("stage: {count: 2}\n");
  EXPECT_NE(msg.find("stage.needed: required key is missing (double: must be set)"), std::string::npos) << msg;
}

TEST(Params, ClosestMatch) {
  EXPECT_EQ(closest_match("resolutoin", {"resolution", "range"}), "resolution");
  EXPECT_EQ(closest_match("zzzzzz", {"resolution", "range"}), "");
}

TEST(Params, YamlText) {
  EXPECT_EQ(to_yaml_text(ParamValue(std::vector<double>{1.5, 2})), "[1.5, 2]");
  EXPECT_EQ(to_yaml_text(ParamValue(std::string("x"))), "\"x\"");
  EXPECT_EQ(to_yaml_text(ParamValue(true)), "true");
  EXPECT_EQ(to_yaml_text(ParamValue(StageConfig::of_type("orb"))), "{type: orb}");
}

}  // namespace
