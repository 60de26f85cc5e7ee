#include "core/log.h"

#include <gtest/gtest.h>

#include "core/fs.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

TEST(Log, JsonLinesToFile) {
  const auto dir = testing::makeTempDir("log");
  const std::string file = (dir / "log.jsonl").string();
  ASSERT_TRUE(setupLogging({"info", true, file}));
  logger("core")->info("hello \"booth\"\nline two");
  logger("core")->debug("hidden at info");
  logger("core")->flush();
  auto text = readFile(file);
  ASSERT_TRUE(text);
  EXPECT_NE(text->find(R"("module":"core")"), std::string::npos) << *text;
  EXPECT_NE(text->find(R"("msg":"hello \"booth\"\nline two")"), std::string::npos) << *text;
  EXPECT_EQ(text->find("hidden"), std::string::npos);
  ASSERT_TRUE(setupLogging({"warn", false, ""}));
  std::filesystem::remove_all(dir);
}

TEST(Log, BadLevelIsAnError) {
  auto s = setupLogging({"loud", false, ""});
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("'loud'"), std::string::npos);
  EXPECT_EQ(logger("x").get(), logger("x").get()) << "one logger per module";
  EXPECT_EQ(jsonEscape("a\tb\x01"), "a\\tb\\u0001");
}

}  // namespace
}  // namespace station
