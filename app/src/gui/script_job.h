// A scene script opened in the modeler, run off the UI thread: python::runSceneScript on a
// thread of its own, so the window keeps drawing while the script runs and Cancel can stop
// it (python::ScriptOptions::cancel). The modeler runs one job at a time and applies its
// scene to the document on the UI thread when it has finished.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"

namespace blot::app::gui {

class ScriptJob {
 public:
  // Starts running the script at `path` with `timeoutSeconds` (0: no limit). `finished` is
  // called on the job's thread when the script has ended (to wake the UI loop); may be empty.
  ScriptJob(std::string path, double timeoutSeconds, std::function<void()> finished = {});
  ~ScriptJob();  // cancels the script and waits for its thread (a long call into C ends first)
  ScriptJob(const ScriptJob&) = delete;
  ScriptJob& operator=(const ScriptJob&) = delete;

  const std::string& path() const { return path_; }
  double seconds() const;  // since the job started

  // Asks the script to stop (UI thread). From then on the job's outcome is "cancelled",
  // even when the script had already ended but its scene was not taken yet: a cancel that a
  // replay sends right after the open always cancels it.
  void cancel() { cancel_.store(true); }
  bool cancelling() const { return cancel_.load(); }

  bool finished() const { return finished_.load(); }
  // Waits up to `ms` milliseconds for the script to end and its `finished` callback to have
  // run; returns whether both happened.
  bool wait(int ms);

  // After finished(): the script's scene, or why there is none (its error, or the cancel).
  struct Outcome {
    std::optional<blobtree::Scene> scene;
    std::optional<Error> error;
    bool cancelled = false;
    bool timedOut = false;  // stopped by its time limit
  };
  Outcome take();

 private:
  void run(double timeoutSeconds);

  std::string path_;
  std::function<void()> onFinished_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::atomic<bool> cancel_{false}, finished_{false};
  bool settled_ = false;  // the finished callback has run (under mutex_)
  std::mutex mutex_;
  std::condition_variable done_;
  std::optional<blobtree::Scene> scene_;
  std::optional<Error> error_;
  bool timedOut_ = false;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace blot::app::gui
