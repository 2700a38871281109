// The modeler's recovery files (app/src/gui/recovery.cpp), without a window: each process
// owns its file, a live process's file is never an orphan, an ended one's is (newest first),
// an explicit path is locked the same way, and unreadable or waiting files are moved aside
// so that autosave goes on. Processes are stand-ins: flock(2) locks belong to an open file,
// so two Recovery objects in one process exclude each other as two processes do; a forked
// child that _exits without its destructors is a process that was killed.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "recovery.h"
#include "test_files.h"

using blot::app::gui::Recovery;
using blot::test::readFile;
using blot::test::TempDir;
using blot::test::writeFile;
namespace fs = std::filesystem;

namespace {

blot::blobtree::Scene sphereScene() {
  return blot::blobtree::loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/sphere.json");
}

// XDG_STATE_HOME pointed at a fresh folder for the test.
class StateDir {
 public:
  StateDir() {
    const char* old = std::getenv("XDG_STATE_HOME");
    if (old) old_ = old, hadOld_ = true;
    ::setenv("XDG_STATE_HOME", dir_.path().c_str(), 1);
  }
  ~StateDir() {
    if (hadOld_) ::setenv("XDG_STATE_HOME", old_.c_str(), 1);
    else ::unsetenv("XDG_STATE_HOME");
  }
  fs::path blot() const { return dir_.path() / "blot"; }

 private:
  TempDir dir_{"blot_recovery"};
  std::string old_;
  bool hadOld_ = false;
};

// A process that autosaves and is then killed: its file stays, its lock goes with it.
std::string crashedProcess() {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    auto* r = new Recovery("", 5);  // never destroyed: the process dies with its lock held
    r->tick(sphereScene(), 1, true, 0);
    const std::string p = r->path();
    if (::write(fds[1], p.data(), p.size()) < 0) ::_exit(2);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string path;
  char buf[512];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) path.append(buf, std::size_t(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  return path;
}

TEST(Recovery, TwoWindowsOwnTwoFilesAndNeitherIsAnOrphan) {
  StateDir state;
  Recovery a("", 5);
  ASSERT_TRUE(a.tick(sphereScene(), 1, true, 0).empty());
  Recovery b("", 5);
  EXPECT_NE(a.path(), b.path());
  EXPECT_EQ(fs::path(a.path()).parent_path(), state.blot());
  EXPECT_TRUE(b.orphans().empty()) << b.orphans().front().path;
  ASSERT_TRUE(b.tick(sphereScene(), 1, true, 0).empty());
  EXPECT_TRUE(fs::exists(a.path()) && fs::exists(b.path()));
  // The lock file names the owner.
  EXPECT_EQ(std::atoi(readFile(a.path() + ".lock").c_str()), int(::getpid()));
  // One window's clean exit removes its own file only.
  b.tick(sphereScene(), 2, false, 1);
  EXPECT_FALSE(fs::exists(b.path()));
  EXPECT_TRUE(fs::exists(a.path()));
  Recovery c("", 5);
  EXPECT_TRUE(c.orphans().empty());
}

TEST(Recovery, AKilledProcessFileIsOfferedNewestFirst) {
  StateDir state;
  Recovery live("", 5);
  live.tick(sphereScene(), 1, true, 0);
  const std::string older = crashedProcess(), newer = crashedProcess();
  ASSERT_NE(older, newer);
  fs::last_write_time(older, fs::last_write_time(newer) - std::chrono::hours(1));
  Recovery r("", 5);
  ASSERT_EQ(r.orphans().size(), 2u);  // not the live one's
  EXPECT_EQ(r.orphans()[0].path, newer);
  EXPECT_EQ(r.orphans()[1].path, older);
  EXPECT_GT(r.orphans()[0].pid, 0);
  EXPECT_NE(r.orphans()[0].pid, int(::getpid()));
  // While one window offers them, another does not.
  {
    Recovery other("", 5);
    EXPECT_TRUE(other.orphans().empty());
  }
  EXPECT_EQ(r.load(0).tree.size(), sphereScene().tree.size());
  r.restored(0);
  EXPECT_FALSE(fs::exists(newer));
  EXPECT_EQ(r.keepForLater(0), older);
  EXPECT_TRUE(fs::exists(older));
  Recovery next("", 5);
  ASSERT_EQ(next.orphans().size(), 1u);
  EXPECT_EQ(next.orphans()[0].path, older);
}

TEST(Recovery, AnUnreadableFileIsKeptAside) {
  StateDir state;
  const std::string crashed = crashedProcess();
  writeFile(crashed, "{\"format\": ");
  Recovery r("", 5);
  ASSERT_EQ(r.orphans().size(), 1u);
  EXPECT_THROW(r.load(0), blot::Error);
  const std::string aside = r.keepCorrupt(0);
  EXPECT_EQ(fs::path(aside).filename(), fs::path(crashed).stem().string() + ".corrupt-1.json");
  EXPECT_EQ(readFile(aside), "{\"format\": ");
  EXPECT_FALSE(fs::exists(crashed));
  EXPECT_TRUE(r.orphans().empty());
  // Autosave goes on.
  EXPECT_TRUE(r.tick(sphereScene(), 1, true, 0).empty());
  EXPECT_TRUE(fs::exists(r.path()));
  Recovery next("", 5);
  EXPECT_TRUE(next.orphans().empty());  // the corrupt file is not offered again
}

TEST(Recovery, AnExplicitPathIsLockedAndItsEarlierWorkWaits) {
  TempDir dir("blot_recovery_explicit");
  const std::string path = (dir.path() / "rec.json").string();
  writeFile(path, readFile(std::string(BLOT_SOURCE_DIR) + "/scenes/sphere.json"));
  auto r = std::make_unique<Recovery>(path, 0.1);
  EXPECT_EQ(r->path(), path);
  ASSERT_EQ(r->orphans().size(), 1u);
  EXPECT_EQ(r->orphans()[0].path, path);
  // A second process on the same path is refused while the first lives.
  EXPECT_THROW(Recovery(path, 0.1), blot::Error);
  // Autosave does not overwrite the earlier work until it is decided.
  blot::blobtree::Scene empty;
  bool wrote = true;
  EXPECT_TRUE(r->blocked());
  EXPECT_TRUE(r->tick(empty, 1, true, 10, false, &wrote).empty());
  EXPECT_FALSE(wrote);
  const std::string kept = r->keepForLater(0);
  EXPECT_EQ(fs::path(kept).filename(), "rec.kept-1.json");
  EXPECT_EQ(blot::blobtree::loadScene(kept).tree.size(), sphereScene().tree.size());
  EXPECT_TRUE(r->tick(empty, 1, true, 20, false, &wrote).empty());
  EXPECT_TRUE(wrote);
  r.reset();
  EXPECT_NO_THROW(Recovery(path, 0.1));
}

}  // namespace
