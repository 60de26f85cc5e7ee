// The fusion config section: defaults, overrides, and errors that name the key.
#include <gtest/gtest.h>

#include "acquisition/fusion/fusion.h"

namespace station::acquisition {
namespace {

TEST(FusionConfig, DefaultsMatchOptionsAndOverridesApply) {
  const ConfigSchema schema = fusionConfigSchema();
  for (const ConfigKey& k : schema.keys()) {
    if (k.type == ConfigType::kSection) continue;
    EXPECT_EQ(k.path.rfind("fusion.", 0), 0u) << k.path;
    EXPECT_FALSE(k.doc.empty()) << k.path;
  }
  auto config = Config::parse("fusion:\n  voxel_size: 0.002\n  carve: false\n", "test.yaml", schema,
                              {"fusion.min_component_share=0.05"});
  ASSERT_TRUE(config) << config.error().toString();
  auto o = fusionOptionsFromConfig(*config);
  ASSERT_TRUE(o) << o.error().toString();
  EXPECT_DOUBLE_EQ(o->voxelSize, 0.002);
  EXPECT_FALSE(o->carve);
  EXPECT_DOUBLE_EQ(o->minComponentShare, 0.05);
  EXPECT_DOUBLE_EQ(o->truncationVoxels, FusionOptions{}.truncationVoxels);
  EXPECT_EQ(o->smoothRadiusPx, FusionOptions{}.smoothRadiusPx);
}

TEST(FusionConfig, OutOfRangeNamesTheKey) {
  const ConfigSchema schema = fusionConfigSchema();
  auto config = Config::parse("fusion:\n  voxel_size: 0.5\n", "test.yaml", schema);
  ASSERT_FALSE(config);
  EXPECT_NE(config.error().message().find("fusion.voxel_size"), std::string::npos)
      << config.error().message();
  FusionOptions o;
  o.floorCutMetres = 0.4;
  o.maxHeightMetres = 0.3;
  auto s = validateFusionOptions(o);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("fusion.max_height_m"), std::string::npos) << s.error().message();
}

}  // namespace
}  // namespace station::acquisition
