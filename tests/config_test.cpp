// Config composition: defaults order, deep merge, removal, overrides, interpolation, errors.
#include <gtest/gtest.h>

#include "qnav/config/config.hpp"
#include "qnav/error.hpp"
#include "test_util.hpp"

using qnav::Config;
using qnav::ConfigError;
using qnav::test::TempDir;

namespace {

// The message of the ConfigError that `f` throws ("" if it throws none).
template <class F>
std::string config_error(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, LaterDefaultsWinAndOwnKeysWinOverAll) {
  TempDir d;
  d.write("a.yaml", "x: 1\ny: 1\nz: 1\n");
  d.write("b.yaml", "x: 2\ny: 2\n");
  const auto c = d.write("c.yaml", "defaults: [a.yaml, b.yaml]\ny: 3\n");
  const Config cfg = Config::load(c);
  EXPECT_EQ(cfg.at("x").as<int>(), 2);
  EXPECT_EQ(cfg.at("y").as<int>(), 3);
  EXPECT_EQ(cfg.at("z").as<int>(), 1);
  EXPECT_FALSE(cfg.has("defaults"));
  ASSERT_EQ(cfg.files().size(), 3u);
  EXPECT_NE(cfg.files()[0].find("a.yaml"), std::string::npos);
  EXPECT_NE(cfg.files()[2].find("c.yaml"), std::string::npos);
}

TEST(Config, DefaultsChainThroughSubfolders) {
  TempDir d;
  d.write("base.yaml", "camera: {width: 256, height: 256}\n");
  d.write("methods/ours.yaml", "defaults: [../base.yaml]\ncamera: {width: 128}\n");
  const auto abl = d.write("ablations/small.yaml", "defaults: [../methods/ours.yaml]\ncamera: {height: 64}\n");
  const Config cfg = Config::load(abl);
  EXPECT_EQ(cfg.at("camera.width").as<int>(), 128);
  EXPECT_EQ(cfg.at("camera.height").as<int>(), 64);
}

TEST(Config, MapsMergeDeeplyListsReplace) {
  TempDir d;
  d.write("a.yaml", "m: {a: {x: 1, y: 2}, b: 3}\nl: [1, 2, 3]\n");
  const auto b = d.write("b.yaml", "defaults: [a.yaml]\nm: {a: {y: 20, z: 30}}\nl: [9]\n");
  const Config cfg = Config::load(b);
  EXPECT_EQ(cfg.at("m.a.x").as<int>(), 1);
  EXPECT_EQ(cfg.at("m.a.y").as<int>(), 20);
  EXPECT_EQ(cfg.at("m.a.z").as<int>(), 30);
  EXPECT_EQ(cfg.at("m.b").as<int>(), 3);
  ASSERT_EQ(cfg.at("l").size(), 1u);
  EXPECT_EQ(cfg.at("l")[0].as<int>(), 9);
}

TEST(Config, ChangingAPluginTypeReplacesTheWholeStage) {
  TempDir d;
  d.write("a.yaml", "pipeline: {stop: {type: fm, min_count: 25, matcher: {type: orb}}, map: {type: octo, r: 1}}\n");
  const auto b = d.write("b.yaml", "defaults: [a.yaml]\npipeline: {stop: {type: budget, max: 3}, map: {r: 2}}\n");
  const Config cfg = Config::load(b);
  EXPECT_EQ(cfg.at("pipeline.stop.type").as<std::string>(), "budget");
  EXPECT_EQ(cfg.at("pipeline.stop.max").as<int>(), 3);
  EXPECT_FALSE(cfg.has("pipeline.stop.min_count"));
  EXPECT_FALSE(cfg.has("pipeline.stop.matcher"));
  EXPECT_EQ(cfg.at("pipeline.map.r").as<int>(), 2);  // same type: merged as usual
  EXPECT_EQ(cfg.at("pipeline.map.type").as<std::string>(), "octo");
  const Config o = Config::load(d.path() / "a.yaml", {"pipeline.stop.type=budget"});
  EXPECT_FALSE(o.has("pipeline.stop.min_count"));
}

TEST(Config, NullRemovesKeysAndWholeStages) {
  TempDir d;
  d.write("a.yaml", "pipeline: {stop: {type: x, k: 1}, map: {type: y, r: 2}}\n");
  d.write("b.yaml", "other: 1\n");
  d.write("c.yaml", "pipeline: {map: {r: null}}\n");
  const auto top = d.write("top.yaml", "defaults: [a.yaml, b.yaml, c.yaml]\npipeline: {stop: null}\n");
  const Config cfg = Config::load(top);
  EXPECT_FALSE(cfg.has("pipeline.stop"));
  EXPECT_TRUE(cfg.has("pipeline.map.type"));
  // c.yaml is a sibling of a.yaml, and its null still removes what a.yaml set.
  EXPECT_FALSE(cfg.has("pipeline.map.r"));
  EXPECT_EQ(cfg.to_yaml().find("null"), std::string::npos);
}

TEST(Config, TypedOverrides) {
  TempDir d;
  const auto f = d.write("a.yaml", "a: {i: 1, d: 1.5, b: false, s: hello, l: [1], m: {k: 1}}\n");
  const Config cfg =
      Config::load(f, {"a.i=42", "a.d=2.25", "a.b=true", "a.s=world", "a.l=[3, 4, 5]", "a.m=null", "new.key=7"});
  EXPECT_EQ(cfg.at("a.i").as<int>(), 42);
  EXPECT_DOUBLE_EQ(cfg.at("a.d").as<double>(), 2.25);
  EXPECT_TRUE(cfg.at("a.b").as<bool>());
  EXPECT_EQ(cfg.at("a.s").as<std::string>(), "world");
  ASSERT_TRUE(cfg.at("a.l").IsSequence());
  EXPECT_EQ(cfg.at("a.l").size(), 3u);
  EXPECT_EQ(cfg.at("a.l")[2].as<int>(), 5);
  EXPECT_FALSE(cfg.has("a.m"));
  EXPECT_EQ(cfg.at("new.key").as<int>(), 7);
  EXPECT_EQ(cfg.origin("a.i"), "override 'a.i=42'");
}

TEST(Config, OverrideErrorsAreClear) {
  TempDir d;
  const auto f = d.write("a.yaml", "a: 1\n");
  EXPECT_NE(config_error([&] { Config::load(f, {"noequals"}); }).find("expected key.path=value"), std::string::npos);
  EXPECT_NE(config_error([&] { Config::load(f, {"a="}); }).find("no value after '='"), std::string::npos);
  EXPECT_NE(config_error([&] { Config::load(f, {"a..b=1"}); }).find("empty component"), std::string::npos);
  EXPECT_NE(config_error([&] { Config::load(f, {"a=[1, 2"}); }).find("cannot parse value '[1, 2'"), std::string::npos);
}

TEST(Config, OriginsNameFileAndLine) {
  TempDir d;
  d.write("a.yaml", "x: 1\nm:\n  k: 2\n");
  const auto b = d.write("b.yaml", "defaults: [a.yaml]\n\nm:\n  j: 3\n");
  const Config cfg = Config::load(b);
  EXPECT_NE(cfg.origin("x").find("a.yaml:1"), std::string::npos) << cfg.origin("x");
  EXPECT_NE(cfg.origin("m.k").find("a.yaml:3"), std::string::npos) << cfg.origin("m.k");
  EXPECT_NE(cfg.origin("m.j").find("b.yaml:4"), std::string::npos) << cfg.origin("m.j");
}

TEST(Config, MissingParentListsWhereItLooked) {
  TempDir d;
  const auto f = d.write("a.yaml", "defaults: [nope.yaml]\n");
  const std::string msg = config_error([&] { Config::load(f); });
  EXPECT_NE(msg.find("a.yaml:1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot find config 'nope.yaml'"), std::string::npos) << msg;
  EXPECT_NE(msg.find((d.path() / "nope.yaml").string()), std::string::npos) << msg;
}

TEST(Config, CyclesAreReported) {
  TempDir d;
  d.write("a.yaml", "defaults: [b.yaml]\n");
  d.write("b.yaml", "defaults: [a.yaml]\n");
  const std::string msg = config_error([&] { Config::load(d.path() / "a.yaml"); });
  EXPECT_NE(msg.find("cycle"), std::string::npos) << msg;
}

TEST(Config, SyntaxErrorsNameFileLineAndColumn) {
  TempDir d;
  const auto f = d.write("bad.yaml", "a: 1\nb: [1, 2\nc: 3\n");
  const std::string msg = config_error([&] { Config::load(f); });
  EXPECT_NE(msg.find("bad.yaml:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("YAML syntax error"), std::string::npos) << msg;
  const auto g = d.write("list.yaml", "- 1\n- 2\n");
  EXPECT_NE(config_error([&] { Config::load(g); }).find("must be a map"), std::string::npos);
  EXPECT_NE(config_error([&] { Config::load(d.path() / "absent.yaml"); }).find("config file not found"),
            std::string::npos);
}

TEST(Config, InterpolationFollowsOverrides) {
  TempDir d;
  const auto f = d.write("a.yaml",
                         "map: {resolution: 0.1}\n"
                         "pipeline:\n"
                         "  occ: {type: octo, resolution: '${map.resolution}', note: 'res=${map.resolution} m'}\n"
                         "  m: {type: orb, ratio: 0.8}\n"
                         "  stop: {type: fm, matcher: '${pipeline.m}'}\n");
  const Config cfg = Config::load(f, {"map.resolution=0.2", "pipeline.stop.matcher.ratio=0.6"});
  EXPECT_DOUBLE_EQ(cfg.at("pipeline.occ.resolution").as<double>(), 0.2);
  EXPECT_EQ(cfg.at("pipeline.occ.note").as<std::string>(), "res=0.2 m");
  EXPECT_EQ(cfg.at("pipeline.stop.matcher.type").as<std::string>(), "orb");
  EXPECT_DOUBLE_EQ(cfg.at("pipeline.stop.matcher.ratio").as<double>(), 0.6);
  EXPECT_DOUBLE_EQ(cfg.at("pipeline.m.ratio").as<double>(), 0.8);  // the referenced map is unchanged
}

TEST(Config, InterpolationErrors) {
  TempDir d;
  const auto f = d.write("a.yaml", "a: '${b.c}'\n");
  const std::string msg = config_error([&] { Config::load(f); });
  EXPECT_NE(msg.find("a.yaml:1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("${b.c} refers to a key that is not set"), std::string::npos) << msg;
  const auto g = d.write("b.yaml", "a: '${a}'\n");
  EXPECT_NE(config_error([&] { Config::load(g); }).find("refers to itself"), std::string::npos);
  const auto h = d.write("c.yaml", "a: '${b}'\nb: '${a}'\n");
  EXPECT_NE(config_error([&] { Config::load(h); }).find("too deeply"), std::string::npos);
}

TEST(Config, LookupsDoNotCreateKeys) {
  const Config cfg = Config::parse("a: {b: 1}\nn: null_marker\n", "inline.yaml");
  EXPECT_FALSE(cfg.has("a.c"));
  EXPECT_FALSE(cfg.has("x.y.z"));
  EXPECT_FALSE(cfg.has("a.b.c"));  // through a scalar: no throw, no key
  EXPECT_EQ(cfg.to_yaml(), "a: {b: 1}\nn: null_marker\n");
}

TEST(Config, OverridesIntoInterpolatedMapsDoNotDependOnOrder) {
  TempDir d;
  const auto f = d.write("a.yaml", "m: {type: orb, ratio: 0.8, features: 1000}\nstop: {matcher: '${m}'}\n");
  const Config one = Config::load(f, {"stop.matcher.ratio=0.6", "m.features=500"});
  const Config two = Config::load(f, {"m.features=500", "stop.matcher.ratio=0.6"});
  for (const Config* c : {&one, &two}) {
    EXPECT_EQ(c->at("stop.matcher.features").as<int>(), 500);
    EXPECT_DOUBLE_EQ(c->at("stop.matcher.ratio").as<double>(), 0.6);
  }
}

TEST(Config, RemovingUnderAnAbsentKeyLeavesNothing) {
  TempDir d;
  const auto f = d.write("a.yaml", "pipeline: {stop: {type: x, matcher: {type: y}}}\n");
  const Config c = Config::load(f, {"pipeline.stop=null", "pipeline.stop.matcher=null"});
  EXPECT_FALSE(c.has("pipeline.stop"));
}

TEST(Config, EmbeddedInterpolationResolvesChains) {
  TempDir d;
  const auto f = d.write("a.yaml", "out: 'run_${seed}'\nseed: '${base}'\nbase: 7\n");
  EXPECT_EQ(Config::load(f).at("out").as<std::string>(), "run_7");
}

TEST(Config, OnlyExplicitNullRemovesInOverrides) {
  TempDir d;
  const auto f = d.write("a.yaml", "colour: red\n");
  EXPECT_EQ(Config::load(f, {"colour=#fff"}).at("colour").as<std::string>(), "#fff");
  EXPECT_FALSE(Config::load(f, {"colour=~"}).has("colour"));
  EXPECT_NE(config_error([&] { Config::load(f, {"colour= "}); }).find("no value after '='"), std::string::npos);
}

TEST(Config, NonStringKeysAreErrors) {
  TempDir d;
  const auto f = d.write("a.yaml", "a: 1\n? [x, y]\n: 2\n");
  const std::string msg = config_error([&] { Config::load(f); });
  EXPECT_NE(msg.find("map keys must be strings"), std::string::npos) << msg;
  EXPECT_NE(msg.find("a.yaml"), std::string::npos) << msg;
}

}  // namespace
