#include "script_job.h"

#include "blot/python/script.h"

namespace blot::app::gui {

ScriptJob::ScriptJob(std::string path, double timeoutSeconds, std::function<void()> finished)
    : path_(std::move(path)), onFinished_(std::move(finished)) {
  thread_ = std::thread([this, timeoutSeconds] { run(timeoutSeconds); });
}

ScriptJob::~ScriptJob() {
  cancel();
  if (thread_.joinable()) thread_.join();
}

void ScriptJob::run(double timeoutSeconds) {
  python::ScriptOptions o;
  o.timeoutSeconds = timeoutSeconds;
  o.cancel = &cancel_;
  std::optional<blobtree::Scene> scene;
  std::optional<Error> error;
  bool timedOut = false;
  try {
    scene = python::runSceneScript(path_, o);
  } catch (const Error& e) {
    error = e;
    timedOut = !cancel_.load() && e.message().rfind("the script was stopped: ", 0) == 0;
  } catch (const std::exception& e) {
    error = Error(e.what(), FileLoc{path_});
  }
  {
    std::lock_guard lock(mutex_);
    scene_ = std::move(scene), error_ = std::move(error), timedOut_ = timedOut;
    finished_.store(true);
  }
  // The callback first, then the waiters: wait() returns only once the callback has run.
  if (onFinished_) onFinished_();
  {
    std::lock_guard lock(mutex_);
    settled_ = true;
  }
  done_.notify_all();
}

double ScriptJob::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool ScriptJob::wait(int ms) {
  std::unique_lock lock(mutex_);
  return done_.wait_for(lock, std::chrono::milliseconds(ms), [&] { return settled_; });
}

ScriptJob::Outcome ScriptJob::take() {
  std::lock_guard lock(mutex_);
  Outcome o;
  if (cancel_.load()) {
    // Stopped where it was, or (ended before the cancel was seen) at no line.
    o.cancelled = true;
    o.error = error_ && error_->message() == "the script was stopped: cancelled"
                  ? *error_
                  : Error("the script was stopped: cancelled", FileLoc{path_});
    return o;
  }
  o.scene = std::move(scene_), o.error = std::move(error_), o.timedOut = timedOut_;
  return o;
}

}  // namespace blot::app::gui
