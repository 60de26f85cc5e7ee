#include "core/config.h"

#include <gtest/gtest.h>

namespace station {
namespace {

ConfigSchema schema() {
  ConfigSchema s;
  s.addInt("sim.seed", 1, 0, 1000000, "", "random seed");
  s.addEnum("sim.noise.preset", "structured-light", {"ideal", "structured-light", "tof", "harsh"},
            "noise model");
  s.addDouble("sim.noise.scale", 1.0, 0.0, 5.0, "", "multiplies every noise amplitude");
  s.addBool("fitting.refine.enabled", true, "refine onto the range scan");
  s.addString("visitor.label", "", "free text shown in the session list");
  s.addString("capture.devices[].driver", "sim", "driver name");
  s.addInt("capture.devices[].frames", 1, 1, 100, "", "frames to capture");
  s.add({"capture.devices[].name", ConfigType::kString, "", -INFINITY, INFINITY, {}, "", "device id", true});
  s.add({"capture.devices[].position",
         ConfigType::kDoubleList,
         "[0, 0, 0]",
         -10,
         10,
         {},
         "m",
         "where it stands"});
  s.add({"sim.body.pose", ConfigType::kMap, "", -INFINITY, INFINITY, {}, "", "joint rotations"});
  return s;
}

TEST(Config, DefaultsAndValues) {
  const ConfigSchema s = schema();
  auto c = Config::parse("sim:\n  seed: 42\n", "t.yaml", s);
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_EQ(c->getInt("sim.seed"), 42);
  EXPECT_EQ(c->getString("sim.noise.preset"), "structured-light");
  EXPECT_DOUBLE_EQ(c->getDouble("sim.noise.scale"), 1.0);
  EXPECT_TRUE(c->getBool("fitting.refine.enabled"));
  EXPECT_TRUE(c->has("sim.seed"));
  EXPECT_FALSE(c->has("sim.noise.scale"));
  EXPECT_THROW(c->getInt("sim.nope"), std::logic_error) << "asking for a key outside the schema is a bug";
  // Absent sections and lists read as empty, never as an invalid node (found by fuzz_config).
  EXPECT_EQ(c->size("capture.devices"), 0u);
  EXPECT_FALSE(c->node("capture.devices").IsDefined());
  EXPECT_FALSE(c->node("sim.body.pose").IsSequence());
}

TEST(Config, ListsOfSections) {
  const ConfigSchema s = schema();
  auto c = Config::parse(
      "capture:\n  devices:\n    - {name: a, frames: 3, position: [1, 2, 3]}\n    - {name: b}\n", "t.yaml",
      s);
  ASSERT_TRUE(c) << c.error().message();
  ASSERT_EQ(c->size("capture.devices"), 2u);
  const Config first = c->item("capture.devices", 0);
  EXPECT_EQ(first.getString("name"), "a");
  EXPECT_EQ(first.getInt("frames"), 3);
  EXPECT_EQ(first.getDoubleList("position"), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(c->item("capture.devices", 1).getInt("frames"), 1);
  EXPECT_EQ(c->item("capture.devices", 1).getString("driver"), "sim");
}

TEST(Config, EveryProblemReportedAtOnce) {
  const ConfigSchema s = schema();
  const std::string text =
      "sim:\n"
      "  sede: 4\n"  // unknown key, did you mean seed
      "  noise:\n"
      "    preset: structured-lite\n"  // bad enum, did you mean
      "    scale: 9\n"                 // out of range
      "fitting:\n"
      "  refine:\n"
      "    enabled: maybe\n"  // not a bool
      "capture:\n"
      "  devices:\n"
      "    - {frames: 0}\n";  // out of range and missing required name
  auto c = Config::parse(text, "booth.yaml", s);
  ASSERT_FALSE(c);
  const std::string m = c.error().message();
  EXPECT_NE(m.find("6 problems"), std::string::npos) << m;
  EXPECT_NE(m.find("booth.yaml:2:3: sim.sede: unknown key; did you mean 'sim.seed'?"), std::string::npos)
      << m;
  EXPECT_NE(m.find("did you mean 'structured-light'"), std::string::npos) << m;
  EXPECT_NE(m.find("sim.noise.scale: 9 is out of range (allowed: 0 to 5)"), std::string::npos) << m;
  EXPECT_NE(m.find("fitting.refine.enabled: 'maybe' is not true or false"), std::string::npos) << m;
  EXPECT_NE(m.find("capture.devices[0].frames: 0 is out of range (allowed: 1 to 100)"), std::string::npos)
      << m;
  EXPECT_NE(m.find("capture.devices[0].name: is required but missing"), std::string::npos) << m;
}

TEST(Config, OverridesWinAndAreChecked) {
  const ConfigSchema s = schema();
  auto c = Config::parse(
      "sim: {seed: 1}\n", "t.yaml", s,
      {"sim.seed=9", "sim.noise.preset=tof", "capture.devices[0].name=x", "capture.devices[0].frames=5"});
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_EQ(c->getInt("sim.seed"), 9);
  EXPECT_EQ(c->getString("sim.noise.preset"), "tof");
  EXPECT_EQ(c->item("capture.devices", 0).getInt("frames"), 5);
  auto bad = Config::parse("", "t.yaml", s, {"sim.seed=-3", "noequals", "sim.bogus=1"});
  ASSERT_FALSE(bad);
  const std::string m = bad.error().message();
  EXPECT_NE(m.find("3 problems"), std::string::npos) << m;
  EXPECT_NE(m.find("not of the form key.path=value"), std::string::npos) << m;
  EXPECT_NE(m.find("sim.bogus: unknown key"), std::string::npos) << m;
}

TEST(Config, BrokenYamlSaysWhere) {
  const ConfigSchema s = schema();
  auto c = Config::parse("sim:\n  seed: [1, 2\n", "broken.yaml", s);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code(), ErrorCode::kParse);
  EXPECT_NE(c.error().message().find("broken.yaml:"), std::string::npos) << c.error().message();
  auto notMap = Config::parse("- a\n- b\n", "list.yaml", s);
  ASSERT_FALSE(notMap);
  EXPECT_NE(notMap.error().message().find("top level must be a map"), std::string::npos);
  auto wrongShape = Config::parse("sim: 3\n", "t.yaml", s);
  ASSERT_FALSE(wrongShape);
  EXPECT_NE(wrongShape.error().message().find("sim: must be a section"), std::string::npos)
      << wrongShape.error().message();
}

TEST(Config, MapKeysAcceptAnySubtreeAndDumpFillsDefaults) {
  const ConfigSchema s = schema();
  auto c = Config::parse("sim:\n  body:\n    pose: {l_elbow: [0, 0, 45]}\ncapture:\n  devices: [{name: a}]\n",
                         "t.yaml", s);
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_TRUE(c->node("sim.body.pose")["l_elbow"].IsSequence());
  const std::string dumped = c->dumpEffective();
  auto again = Config::parse(dumped, "dump.yaml", s);
  ASSERT_TRUE(again) << dumped << "\n" << again.error().message();
  EXPECT_TRUE(again->has("sim.noise.scale")) << dumped;
  EXPECT_TRUE(again->item("capture.devices", 0).has("frames")) << dumped;
  EXPECT_EQ(again->getString("sim.noise.preset"), "structured-light");
}

TEST(Config, MarkdownListsEveryKey) {
  const ConfigSchema s = schema();
  const std::string md = s.markdown();
  for (const ConfigKey& k : s.keys()) {
    if (k.type == ConfigType::kSection) continue;
    EXPECT_NE(md.find("`" + k.path + "`"), std::string::npos) << k.path;
  }
  EXPECT_EQ(editDistance("seed", "sede"), 2u);
  EXPECT_EQ(editDistance("", "abc"), 3u);
}

}  // namespace
}  // namespace station
