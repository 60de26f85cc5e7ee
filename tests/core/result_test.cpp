#include "core/result.h"

#include <gtest/gtest.h>

#include <memory>

namespace station {
namespace {

Result<int> parsePositive(int v) {
  if (v <= 0) return Error(ErrorCode::kInvalidArgument, "value " + std::to_string(v) + " is not positive");
  return v;
}

Result<int> doubled(int v) {
  STATION_ASSIGN_OR_RETURN(int x, parsePositive(v));
  return 2 * x;
}

Status check(int v) {
  STATION_TRY(parsePositive(v));
  return ok();
}

TEST(Result, HoldsValueOrError) {
  Result<int> good = parsePositive(3);
  ASSERT_TRUE(good);
  EXPECT_EQ(*good, 3);
  Result<int> bad = parsePositive(-1);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(bad.error().message(), "value -1 is not positive");
  EXPECT_EQ(bad.value_or(7), 7);
}

TEST(Result, MacrosPropagate) {
  EXPECT_EQ(*doubled(4), 8);
  EXPECT_FALSE(doubled(0));
  EXPECT_TRUE(check(1));
  EXPECT_EQ(check(0).error().code(), ErrorCode::kInvalidArgument);
}

TEST(Result, MoveOnlyValues) {
  Result<std::unique_ptr<int>> r = std::make_unique<int>(5);
  ASSERT_TRUE(r);
  std::unique_ptr<int> p = std::move(r).value();
  EXPECT_EQ(*p, 5);
}

TEST(Error, ErrnoTextAndContext) {
  Error e = Error::fromErrno("cannot open /nope", ENOENT);
  EXPECT_EQ(e.code(), ErrorCode::kIo);
  EXPECT_NE(e.toString().find("No such file"), std::string::npos) << e.toString();
  Error c = e.withContext("loading body");
  EXPECT_EQ(c.message(), "loading body: cannot open /nope");
  EXPECT_EQ(c.sysErrno(), ENOENT);
  EXPECT_STREQ(errorCodeName(ErrorCode::kParse), "parse");
}

}  // namespace
}  // namespace station
