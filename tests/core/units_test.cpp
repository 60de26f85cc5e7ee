#include "core/units.h"

#include <gtest/gtest.h>

#include <cmath>

namespace station {
namespace {

TEST(Units, DetectsFromHumanHeight) {
  EXPECT_EQ(*detectUnitFromHeight(1.75), LengthUnit::kMetre);
  EXPECT_EQ(*detectUnitFromHeight(16.7), LengthUnit::kDecimetre);
  EXPECT_EQ(*detectUnitFromHeight(172.0), LengthUnit::kCentimetre);
  EXPECT_EQ(*detectUnitFromHeight(1812.0), LengthUnit::kMillimetre);
  EXPECT_EQ(*detectUnitFromHeight(0.9), LengthUnit::kMetre);  // a child
}

TEST(Units, RefusesWhatIsNoPerson) {
  auto r = detectUnitFromHeight(50000.0);  // a 50 m mesh in metres, 50 m in mm is 50 m too
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("person"), std::string::npos);
  EXPECT_FALSE(detectUnitFromHeight(0.0));
  EXPECT_FALSE(detectUnitFromHeight(std::nan("")));
  EXPECT_FALSE(detectUnitFromHeight(3.5));  // 3.5 m, 35 cm, 3.5 mm: nothing fits
}

TEST(Units, ExplicitOverride) {
  EXPECT_EQ(*resolveUnit("mm", 1.8), LengthUnit::kMillimetre);
  EXPECT_EQ(*resolveUnit("auto", 18.0), LengthUnit::kDecimetre);
  auto bad = resolveUnit("inch", 1.8);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("'inch'"), std::string::npos);
  EXPECT_DOUBLE_EQ(metresPerUnit(LengthUnit::kCentimetre), 0.01);
  EXPECT_EQ(*parseUnit("decimetres"), LengthUnit::kDecimetre);
}

}  // namespace
}  // namespace station
