// The session index: create, state machine, failure with the last good state, stage timings, delete that
// leaves no trace, and a store reopened after the process went away.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "acquisition/store/session_store.h"
#include "core/fs.h"

namespace station::acquisition {
namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("store_" + name);
  fs::remove_all(dir);
  return dir;
}

TEST(SessionStore, CreatesSessionsWithTheirFolderAndRow) {
  const fs::path root = freshDir("create");
  auto store = SessionStore::open(root);
  ASSERT_TRUE(store) << store.error().toString();
  auto a = store->create("visitor A", "demo.yaml");
  ASSERT_TRUE(a) << a.error().toString();
  EXPECT_TRUE(fs::is_directory(a->dir));
  EXPECT_EQ(a->dir.parent_path(), fs::absolute(root));
  EXPECT_EQ(a->state, SessionState::kCreated);
  auto b = store->create("visitor B", "demo.yaml");
  ASSERT_TRUE(b);
  EXPECT_NE(a->id, b->id);
  auto all = store->list();
  ASSERT_TRUE(all);
  ASSERT_EQ(all->size(), 2u);
  auto got = store->get(a->id);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->label, "visitor A");
  EXPECT_EQ(got->configName, "demo.yaml");
  EXPECT_TRUE(fs::exists(root / "sessions.db"));
}

TEST(SessionStore, StateMachineFailureAndTimingsSurviveReopening) {
  const fs::path root = freshDir("states");
  std::string id;
  {
    auto store = SessionStore::open(root);
    ASSERT_TRUE(store);
    auto s = store->create("", "x.yaml");
    ASSERT_TRUE(s);
    id = s->id;
    ASSERT_TRUE(store->setState(id, SessionState::kCapturing));
    ASSERT_TRUE(store->setState(id, SessionState::kCaptured));
    ASSERT_TRUE(store->recordStage(id, {"capture", 1.25, 1234}));
    ASSERT_TRUE(store->fail(id, "fusion: no valid pixels"));
    EXPECT_FALSE(store->setState(id, SessionState::kFailed));  // failures need a reason
  }
  auto store = SessionStore::open(root);
  ASSERT_TRUE(store);
  auto s = store->get(id);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, SessionState::kFailed);
  EXPECT_EQ(s->failedAt, SessionState::kCaptured);
  EXPECT_EQ(s->reason, "fusion: no valid pixels");
  ASSERT_EQ(s->stages.size(), 1u);
  EXPECT_EQ(s->stages[0].stage, "capture");
  EXPECT_DOUBLE_EQ(s->stages[0].seconds, 1.25);
  // Failing again keeps the last good state, not "failed".
  ASSERT_TRUE(store->fail(id, "again"));
  EXPECT_EQ(store->get(id)->failedAt, SessionState::kCaptured);
  ASSERT_TRUE(store->setState(id, SessionState::kFused));
  EXPECT_EQ(store->get(id)->reason, "");
}

TEST(SessionStore, DeleteRemovesFilesRowsAndLabelBytes) {
  const fs::path root = freshDir("delete");
  auto store = SessionStore::open(root);
  ASSERT_TRUE(store);
  auto s = store->create("Ms Unforgettable-Label", "x.yaml");
  ASSERT_TRUE(s);
  ASSERT_TRUE(writeFileAtomic(s->dir / "raw" / "head" / "frame_0000.png", "pixels"));
  ASSERT_TRUE(store->recordStage(s->id, {"capture", 1.0, 1}));
  ASSERT_TRUE(store->remove(s->id));
  EXPECT_FALSE(fs::exists(s->dir));
  auto gone = store->get(s->id);
  ASSERT_FALSE(gone);
  EXPECT_EQ(gone.error().code(), ErrorCode::kNotFound);
  EXPECT_NE(gone.error().message().find("sessions list"), std::string::npos);
  // Neither the database nor its WAL keeps the visitor's label.
  for (const char* file : {"sessions.db", "sessions.db-wal"}) {
    if (!fs::exists(root / file)) continue;
    auto bytes = readFile(root / file);
    ASSERT_TRUE(bytes);
    EXPECT_EQ(bytes->find("Unforgettable"), std::string::npos) << file;
  }
  EXPECT_FALSE(store->remove(s->id));
}

TEST(SessionStore, UnusableFolderIsAClearError) {
  const fs::path root = freshDir("blocked");
  fs::create_directories(root.parent_path());
  std::ofstream(root) << "a file, not a folder";
  auto store = SessionStore::open(root / "sessions");
  ASSERT_FALSE(store);
  EXPECT_NE(store.error().message().find("--sessions"), std::string::npos);
  fs::remove(root);
}

TEST(SessionStore, StateNamesRoundTrip) {
  for (SessionState s :
       {SessionState::kCreated, SessionState::kCapturing, SessionState::kCaptured, SessionState::kFused,
        SessionState::kFitted, SessionState::kExported, SessionState::kFailed}) {
    auto back = parseSessionState(sessionStateName(s));
    ASSERT_TRUE(back);
    EXPECT_EQ(*back, s);
  }
  EXPECT_FALSE(parseSessionState("finished"));
  EXPECT_GT(peakRssBytes(), 0);
}

}  // namespace
}  // namespace station::acquisition
