// The modeler's scene-script jobs (app/src/gui/script_job.h), without a window: a script runs
// on the job's thread and its scene or error is taken on this one; a cancel stops an endless
// script at its line and wins over a script that has ended but was not taken yet; the time
// limit is an error of its own; destroying a running job stops it.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "script_job.h"

using namespace blot;
using blot::app::gui::ScriptJob;

namespace {

std::string writeScript(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / ("blot_test_script_job_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

const char* kForever = "import blot\nwhile True:\n    pass\n";

}  // namespace

TEST(ScriptJob, AQuickScriptGivesItsScene) {
  std::atomic<int> called{0};
  ScriptJob job(writeScript("quick.py", "import blot\nscene = blot.point(radius=2)\n"), 0, [&] { ++called; });
  ASSERT_TRUE(job.wait(60000));
  EXPECT_EQ(called.load(), 1);
  ScriptJob::Outcome o = job.take();
  ASSERT_TRUE(o.scene) << (o.error ? o.error->what() : "");
  EXPECT_EQ(o.scene->tree.size(), 1u);
  EXPECT_FALSE(o.cancelled || o.timedOut);
}

TEST(ScriptJob, CancelStopsAnEndlessScriptAtItsLine) {
  const std::string path = writeScript("forever.py", kForever);
  ScriptJob job(path, 0);
  EXPECT_FALSE(job.wait(200));  // still running
  job.cancel();
  ASSERT_TRUE(job.wait(60000));
  ScriptJob::Outcome o = job.take();
  EXPECT_TRUE(o.cancelled);
  EXPECT_FALSE(o.scene);
  ASSERT_TRUE(o.error);
  EXPECT_EQ(o.error->message(), "the script was stopped: cancelled");
  EXPECT_EQ(o.error->location().file, path);
  EXPECT_GE(o.error->location().line, 2);
}

TEST(ScriptJob, ACancelBeforeTheSceneIsTakenWins) {
  ScriptJob job(writeScript("quick2.py", "import blot\nscene = blot.point()\n"), 0);
  ASSERT_TRUE(job.wait(60000));
  job.cancel();
  ScriptJob::Outcome o = job.take();
  EXPECT_TRUE(o.cancelled);
  EXPECT_FALSE(o.scene);
  ASSERT_TRUE(o.error);
  EXPECT_EQ(o.error->message(), "the script was stopped: cancelled");
}

TEST(ScriptJob, TheTimeLimitIsAnError) {
  ScriptJob job(writeScript("forever2.py", kForever), 0.3);
  ASSERT_TRUE(job.wait(60000));
  ScriptJob::Outcome o = job.take();
  EXPECT_TRUE(o.timedOut);
  EXPECT_FALSE(o.cancelled);
  ASSERT_TRUE(o.error);
  EXPECT_NE(o.error->message().find("it ran past its time limit of 0.3 s"), std::string::npos) << o.error->what();
}

TEST(ScriptJob, DestroyingARunningJobStopsIt) {
  { ScriptJob job(writeScript("forever3.py", kForever), 0); }
  // The interpreter is free for the next script.
  ScriptJob next(writeScript("quick3.py", "import blot\nscene = blot.point()\n"), 0);
  ASSERT_TRUE(next.wait(60000));
  EXPECT_TRUE(next.take().scene);
}
