#include "core/fs.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include "tests/support/test_data.h"

namespace station {
namespace {

std::string gzipString(const std::string& text) {
  z_stream s{};
  deflateInit2(&s, 6, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY);
  std::string out(compressBound(text.size()) + 64, '\0');
  s.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  s.avail_in = static_cast<uInt>(text.size());
  s.next_out = reinterpret_cast<Bytef*>(out.data());
  s.avail_out = static_cast<uInt>(out.size());
  deflate(&s, Z_FINISH);
  out.resize(s.total_out);
  deflateEnd(&s);
  return out;
}

TEST(Fs, AtomicWriteThenRead) {
  const auto dir = testing::makeTempDir("fs");
  const auto file = dir / "sub" / "a.txt";
  ASSERT_TRUE(writeFileAtomic(file, "hello"));
  ASSERT_TRUE(writeFileAtomic(file, "world"));
  auto text = readFile(file);
  ASSERT_TRUE(text);
  EXPECT_EQ(*text, "world");
  for (const auto& entry : std::filesystem::directory_iterator(dir / "sub")) {
    EXPECT_EQ(entry.path().filename(), "a.txt") << "temporary file left behind";
  }
  std::filesystem::remove_all(dir);
}

TEST(Fs, MissingFileSaysWhat) {
  auto r = readFile("/nonexistent/dir/file.ply");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), ErrorCode::kNotFound);
  EXPECT_NE(r.error().toString().find("/nonexistent/dir/file.ply"), std::string::npos);
  EXPECT_NE(r.error().toString().find("No such file"), std::string::npos);
}

TEST(Fs, SizeLimitAndDirectory) {
  const auto dir = testing::makeTempDir("fs2");
  ASSERT_TRUE(writeFileAtomic(dir / "big", std::string(1000, 'x')));
  EXPECT_FALSE(readFile(dir / "big", 100));
  EXPECT_FALSE(readFile(dir));
  std::filesystem::remove_all(dir);
}

TEST(Fs, GzipRoundTripAndCorruption) {
  const std::string text(100000, 'a');
  const std::string gz = gzipString(text + "tail");
  auto back = gunzip(gz, "x.gz");
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, text + "tail");
  auto truncated = gunzip(gz.substr(0, gz.size() / 2), "x.gz");
  ASSERT_FALSE(truncated);
  EXPECT_NE(truncated.error().message().find("x.gz"), std::string::npos);
  std::string corrupt = gz;
  corrupt[12] ^= 0x5a;
  corrupt[13] ^= 0x33;
  EXPECT_FALSE(gunzip(corrupt, "x.gz"));
  EXPECT_FALSE(gunzip(gz, "bomb.gz", 1000)) << "inflation limit must be enforced";
}

}  // namespace
}  // namespace station
