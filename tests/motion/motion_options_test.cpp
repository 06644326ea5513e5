// The motion navigator's options: the key table behind config files and `--set`, their errors,
// and the YAML round trip.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "terrafis/terrain/motion_navigator.h"

namespace terrafis::terrain {
namespace {

namespace fs = std::filesystem;

fs::path TempFile(const std::string& name, const std::string& text) {
  const fs::path p =
      fs::temp_directory_path() / ("terrafis_motion_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p;
}

// The perception is the paper's in both the default and the "paper" preset (Sec. III-A).
TEST(MotionOptions, PerceptionIsThePapers) {
  for (const MotionNavigatorOptions& o : {MotionNavigatorOptions(), PaperMotionOptions()}) {
    std::string why;
    EXPECT_TRUE(o.IsValid(&why)) << why;
    EXPECT_EQ(o.max_features, 250);
    EXPECT_EQ(o.min_distance, 30);
    EXPECT_EQ(o.redetect_below, 125);
    EXPECT_EQ(o.init_frames, 10);
    EXPECT_EQ(o.decision_interval, 2);
    EXPECT_EQ(o.hfov_deg, 45);
  }
  EXPECT_EQ(PaperMotionOptions().max_rotation_deg, 1);
}

TEST(MotionOptions, SetParsesEachKind) {
  MotionNavigatorOptions o;
  std::string error;
  ASSERT_TRUE(SetMotionOption("max_features", "300", &o, &error)) << error;
  ASSERT_TRUE(SetMotionOption("max_rotation_deg", "2.5", &o, &error)) << error;
  ASSERT_TRUE(SetMotionOption("memory", "false", &o, &error)) << error;
  ASSERT_TRUE(SetMotionOption("scoring_rules", "/x/y.rules", &o, &error)) << error;
  EXPECT_EQ(o.max_features, 300);
  EXPECT_EQ(o.max_rotation_deg, 2.5);
  EXPECT_FALSE(o.memory);
  EXPECT_EQ(o.scoring_rules, "/x/y.rules");
}

TEST(MotionOptions, BadValuesAndUnknownKeysAreErrors) {
  MotionNavigatorOptions o;
  std::string error;
  EXPECT_FALSE(SetMotionOption("max_features", "12x", &o, &error));
  EXPECT_EQ(error, "motion option max_features: '12x' is not an integer");
  EXPECT_FALSE(SetMotionOption("memory", "maybe", &o, &error));
  EXPECT_EQ(error, "motion option memory: 'maybe' is not true or false");
  EXPECT_FALSE(SetMotionOption("forward_speed", "nan", &o, &error));
  EXPECT_EQ(error, "motion option forward_speed: 'nan' is not a finite number");
  EXPECT_FALSE(SetMotionOption("max_rotaton_deg", "1", &o, &error));
  EXPECT_EQ(error.rfind("unknown motion option 'max_rotaton_deg' (options: max_features, ", 0), 0u)
      << error;
  EXPECT_EQ(o.max_features, 250);  // failed sets leave the value alone
}

TEST(MotionOptions, EveryKeyIsListedOnce) {
  const std::vector<std::string> keys = MotionOptionKeys();
  EXPECT_EQ(keys.size(), 32u);
  for (std::size_t i = 0; i < keys.size(); ++i)
    for (std::size_t j = i + 1; j < keys.size(); ++j) EXPECT_NE(keys[i], keys[j]);
}

TEST(MotionOptions, IsValidNamesTheProblem) {
  MotionNavigatorOptions o;
  o.redetect_below = 300;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "redetect_below must be in [0, max_features]");
  o = MotionNavigatorOptions();
  o.max_rotation_deg = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "max_rotation_deg must be in (0, 45]");
}

TEST(MotionOptions, YamlRoundTrip) {
  MotionNavigatorOptions o;
  o.memory = false;
  o.forward_speed = 0.35;
  o.max_rotation_deg = 1.5;
  o.steering_rules = "/tmp/steer.rules";
  o.memory_frames = 17;
  const fs::path file = TempFile("roundtrip.yaml", MotionOptionsYaml(o));
  MotionNavigatorOptions back;
  std::string error;
  ASSERT_TRUE(LoadMotionOptions(file.string(), &back, &error)) << error;
  EXPECT_EQ(MotionOptionsYaml(back), MotionOptionsYaml(o));
  EXPECT_FALSE(back.memory);
  EXPECT_EQ(back.forward_speed, 0.35);
  EXPECT_EQ(back.memory_frames, 17);
  fs::remove(file);
}

TEST(MotionOptions, YamlErrorsHaveAPosition) {
  const fs::path file = TempFile("bad.yaml", "memory: false\nmax_rotatio: 2\n");
  MotionNavigatorOptions o;
  std::string error;
  EXPECT_FALSE(LoadMotionOptions(file.string(), &o, &error));
  EXPECT_EQ(error.rfind(file.string() + ":2:1: error: unknown motion option 'max_rotatio'", 0), 0u)
      << error;
  EXPECT_TRUE(o.memory);  // nothing applied from a bad file (the default stays)
  const fs::path invalid = TempFile("invalid.yaml", "init_frames: 0\n");
  EXPECT_FALSE(LoadMotionOptions(invalid.string(), &o, &error));
  EXPECT_EQ(error, invalid.string() + ":1:1: error: init_frames must be at least 1");
  EXPECT_FALSE(LoadMotionOptions("/nonexistent/m.yaml", &o, &error));
  EXPECT_EQ(error, "/nonexistent/m.yaml: error: cannot open motion options file");
  fs::remove(file);
  fs::remove(invalid);
}

TEST(MotionOptions, CreateRejectsInvalidOptionsAndMissingRules) {
  MotionNavigatorOptions o;
  o.decision_interval = 0;
  std::string error;
  EXPECT_EQ(MotionNavigator::Create(o, &error), nullptr);
  EXPECT_EQ(error, "invalid motion options: decision_interval must be at least 1 frame");
  o = MotionNavigatorOptions();
  o.scoring_rules = "/nonexistent/scoring.rules";
  EXPECT_EQ(MotionNavigator::Create(o, &error), nullptr);
  EXPECT_NE(error.find("/nonexistent/scoring.rules"), std::string::npos) << error;
}

// The default is the project's navigator; preset=paper is Ravari et al. (2009) as written.
TEST(MotionOptions, PresetsReplaceEveryOption) {
  const MotionNavigatorOptions shipped;
  EXPECT_EQ(shipped.steering_table, "avoid");
  EXPECT_TRUE(shipped.tie_break);
  EXPECT_TRUE(shipped.feature_deficit);
  EXPECT_TRUE(shipped.deficit_middle_only);
  EXPECT_EQ(shipped.deficit_history, 0.05);
  EXPECT_TRUE(shipped.pitch_correction);
  EXPECT_EQ(shipped.max_rotation_deg, 3);
  EXPECT_EQ(shipped.column_smoothing, 0.5);
  EXPECT_TRUE(shipped.memory);
  MotionNavigatorOptions o;
  std::string error;
  ASSERT_TRUE(SetMotionOption("max_features", "300", &o, &error)) << error;
  ASSERT_TRUE(SetMotionOption("preset", "paper", &o, &error)) << error;
  EXPECT_EQ(MotionOptionsYaml(o), MotionOptionsYaml(PaperMotionOptions()));
  EXPECT_EQ(o.max_features, 250);  // the paper's, not the earlier 300
  EXPECT_EQ(o.steering_table, "paper");
  EXPECT_EQ(o.max_rotation_deg, 1);
  EXPECT_FALSE(o.tie_break || o.feature_deficit || o.pitch_correction || o.memory ||
               o.imu_discount);
  EXPECT_EQ(o.column_smoothing, 1);
  ASSERT_TRUE(SetMotionOption("preset", "default", &o, &error)) << error;
  EXPECT_EQ(MotionOptionsYaml(o), MotionOptionsYaml(shipped));
  EXPECT_FALSE(SetMotionOption("preset", "papers", &o, &error));
  EXPECT_EQ(error, "motion option preset: 'papers' is not default or paper");
  o.steering_table = "straight";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "steering_table must be avoid or paper");
  std::string created_error;
  EXPECT_EQ(MotionNavigator::Create(o, &created_error), nullptr);
  EXPECT_EQ(created_error, "invalid motion options: steering_table must be avoid or paper");
  o = shipped;
  o.deficit_history = 1.5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "deficit_history must be in [0, 1]");
}

TEST(MotionOptions, ControllerTakesKeysAndConfig) {
  std::string error;
  EXPECT_EQ(MakeMotionController({{"memory", "perhaps"}}, &error), nullptr);
  EXPECT_EQ(error, "motion option memory: 'perhaps' is not true or false");
  const fs::path file = TempFile("controller.yaml", "memory: true\n");
  auto controller =
      MakeMotionController({{"config", file.string()}, {"memory_frames", "5"}}, &error);
  ASSERT_NE(controller, nullptr) << error;
  EXPECT_EQ(controller->Name(), "motion");
  // A preset with other keys (applied after it, MakeMotionController), and a bad preset.
  EXPECT_NE(MakeMotionController({{"preset", "paper"}, {"max_rotation_deg", "2"}}, &error), nullptr)
      << error;
  EXPECT_EQ(MakeMotionController({{"preset", "none"}}, &error), nullptr);
  EXPECT_EQ(error, "motion option preset: 'none' is not default or paper");
  EXPECT_EQ(MakeMotionController({{"log", "/nonexistent/dir/log.jsonl"}}, &error), nullptr);
  EXPECT_EQ(error, "cannot write the motion decision log '/nonexistent/dir/log.jsonl'");
  fs::remove(file);
}

}  // namespace
}  // namespace terrafis::terrain
