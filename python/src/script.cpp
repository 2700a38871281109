#include "blot/python/script.h"

#include <pybind11/embed.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <thread>

#include "blot/blobtree/error.h"
#include "module.h"

// The module embedded in the executable: `import blot` inside a script finds it first.
PYBIND11_EMBEDDED_MODULE(blot, m) { blot::python::defineModule(m); }

namespace blot::python {

namespace py = pybind11;

namespace {

// Scripts run one at a time: they share the interpreter's sys.argv, sys.stdout, sys.path
// and blot.frame. Taken before the GIL (never the other way round).
std::mutex& scriptMutex() {
  static std::mutex m;
  return m;
}

// One interpreter for the process, started on first use and left running (finalising and
// restarting CPython with extension modules such as NumPy loaded is not supported). Starting
// it leaves the GIL held by the starting thread; it is released at once, so that a script can
// run on any thread later (each run takes the GIL for itself). Called with scriptMutex held.
void ensureInterpreter() {
  if (Py_IsInitialized()) return;
  py::initialize_interpreter(/*init_signal_handlers=*/false);
  // The main thread state stays alive (kept here); gil_scoped_acquire takes it back on this thread.
  static PyThreadState* const starter = PyEval_SaveThread();
  (void)starter;
}

// The innermost traceback frame in `file` (the script), or the innermost frame at all.
int lineInScript(py::handle tb, const std::string& file) {
  int line = 0, anyLine = 0;
  for (py::handle t = tb; t && !t.is_none(); t = t.attr("tb_next")) {
    const int l = t.attr("tb_lineno").cast<int>();
    anyLine = l;
    const std::string f = t.attr("tb_frame").attr("f_code").attr("co_filename").cast<std::string>();
    if (f == file) line = l;
  }
  return line ? line : anyLine;
}

// Stops a running script from another thread when its time is up or `cancel` is set: it
// raises an exception in the script's thread (PyThreadState_SetAsyncExc, delivered between
// bytecodes). Created and destroyed on the script's thread with the GIL held.
class ScriptWatchdog {
 public:
  ScriptWatchdog(const ScriptOptions& o) : timeout_(o.timeoutSeconds), cancel_(o.cancel) {
    if (!(timeout_ > 0) && !cancel_) return;
    target_ = PyThread_get_thread_ident();
    thread_ = std::thread([this] { watch(); });
  }
  ~ScriptWatchdog() { finish(); }

  // Called when the script's code has returned (or raised), with the GIL held: the watchdog
  // then never fires, and an exception it posted too late is taken back.
  void finish() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    PyThreadState_SetAsyncExc(target_, nullptr);
    // The watchdog may be waiting for the GIL to see `done_`: let it have it.
    py::gil_scoped_release release;
    thread_.join();
  }

  // Why the script was stopped ("" when it was not).
  std::string reason() const {
    std::lock_guard lock(mutex_);
    return reason_;
  }

 private:
  void watch() {
    using Clock = std::chrono::steady_clock;
    const auto deadline = timeout_ > 0 ? Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                            std::chrono::duration<double>(timeout_))
                                       : Clock::time_point::max();
    std::string why;
    {
      std::unique_lock lock(mutex_);
      // Wake at the deadline, or every 20 ms to look at the cancel flag.
      while (!done_) {
        if (cancel_ && cancel_->load()) {
          why = "cancelled";
          break;
        }
        if (Clock::now() >= deadline) {
          char buf[96];
          std::snprintf(buf, sizeof buf, "it ran past its time limit of %g s", timeout_);
          why = buf;
          break;
        }
        wake_.wait_until(lock, cancel_ ? std::min(deadline, Clock::now() + std::chrono::milliseconds(20)) : deadline);
      }
      if (done_) return;
    }
    // KeyboardInterrupt (Python's own stop, as for Ctrl-C) passes `except Exception:`; it is
    // raised again every 100 ms while the script goes on, so one that swallows it (a bare
    // `except:`) is stopped at its next bytecode outside such a handler.
    for (;;) {
      {
        py::gil_scoped_acquire gil;
        std::lock_guard lock(mutex_);
        if (done_) return;
        reason_ = why;
        PyThreadState_SetAsyncExc(target_, PyExc_KeyboardInterrupt);
      }
      std::unique_lock lock(mutex_);
      if (wake_.wait_for(lock, std::chrono::milliseconds(100), [&] { return done_; })) return;
    }
  }

  double timeout_;
  const std::atomic<bool>* cancel_;
  unsigned long target_ = 0;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::string reason_;
  std::thread thread_;
};

}  // namespace

bool isScript(const std::string& path) { return path.size() > 3 && path.compare(path.size() - 3, 3, ".py") == 0; }

blobtree::Scene runSceneScript(const std::string& path, const ScriptOptions& options) {
  const std::string text = blobtree::readTextFile(path, 16u << 20);
  std::lock_guard one(scriptMutex());
  ensureInterpreter();
  py::gil_scoped_acquire gil;
  try {
    py::module_ blot = py::module_::import("blot");
    blot.attr("frame") = options.frame;
    py::module_ sys = py::module_::import("sys");
    sys.attr("argv") = py::make_tuple(path);
    // The script's folder first on sys.path, so it can import its own helpers.
    const std::string dir = std::filesystem::absolute(path).parent_path().string();
    py::list sysPath = sys.attr("path");
    if (!sysPath.contains(dir)) sysPath.insert(0, dir);
    py::dict globals;
    ScriptWatchdog watchdog(options);
    globals["__name__"] = "__main__";
    globals["__file__"] = path;
    globals["__builtins__"] = py::module_::import("builtins");
    // compile() names the file, so tracebacks and syntax errors point into the script.
    py::module_ builtins = py::module_::import("builtins");
    // The script's print() goes to stderr: stdout is the command's own output (info --json,
    // eval --json), which a script's chatter must not corrupt.
    py::object stdoutBefore = sys.attr("stdout");
    sys.attr("stdout") = sys.attr("stderr");
    try {
      builtins.attr("exec")(builtins.attr("compile")(text, path, "exec"), globals);
    } catch (py::error_already_set& e) {
      watchdog.finish();
      sys.attr("stdout") = stdoutBefore;
      if (std::string why = watchdog.reason(); !why.empty())
        throw Error("the script was stopped: " + why, FileLoc{path, lineInScript(e.trace(), path), 0});
      throw;
    } catch (...) {
      watchdog.finish();
      sys.attr("stdout") = stdoutBefore;
      throw;
    }
    watchdog.finish();
    sys.attr("stdout") = stdoutBefore;
    if (!globals.contains("scene"))
      throw Error("the script defines no `scene` (assign a blot.Scene, or a node, to a global named scene)",
                  FileLoc{path});
    py::object s = globals["scene"];
    py::object sceneType = blot.attr("Scene");
    if (py::isinstance(s, blot.attr("Node"))) s = sceneType(s);
    if (!py::isinstance(s, sceneType))
      throw Error("`scene` must be a blot.Scene or a blot node, not " +
                      s.get_type().attr("__name__").cast<std::string>(),
                  FileLoc{path});
    // The C++ scene behind the Python object (what its document would load as).
    return *sceneOfObject(s);
  } catch (py::error_already_set& e) {
    // Syntax errors carry their own place; other errors the traceback's frame in the script.
    if (e.matches(PyExc_SyntaxError)) {
      py::object v = e.value();
      const int line = v.attr("lineno").is_none() ? 0 : v.attr("lineno").cast<int>();
      const int col = v.attr("offset").is_none() ? 0 : v.attr("offset").cast<int>();
      throw Error("SyntaxError: " + py::str(v.attr("msg")).cast<std::string>(), FileLoc{path, line, col});
    }
    const std::string type = e.type().attr("__name__").cast<std::string>();
    const std::string msg = py::str(e.value()).cast<std::string>();
    const int line = lineInScript(e.trace(), path);
    throw Error(type + ": " + msg, FileLoc{path, line, 0});
  }
}

blobtree::Scene loadSceneOrScript(const std::string& path, const ScriptOptions& options) {
  return isScript(path) ? runSceneScript(path, options) : blobtree::loadScene(path);
}

}  // namespace blot::python
