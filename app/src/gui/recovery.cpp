#include "recovery.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string_view>
#include <system_error>

#include "blot/blobtree/error.h"

namespace blot::app::gui {

namespace fs = std::filesystem;

namespace {

// Whether a file name is a recovery file or its lock: "recovery.json" or
// "recovery-PID-START.json", each optionally followed by ".lock" (isLock then set).
bool isRecoveryName(std::string_view n, bool& isLock) {
  isLock = n.size() > 5 && n.substr(n.size() - 5) == ".lock";
  if (isLock) n.remove_suffix(5);
  if (n.size() < 13 || n.substr(0, 8) != "recovery" || n.substr(n.size() - 5) != ".json") return false;
  n = n.substr(8, n.size() - 13);  // "" or "-PID-START"
  if (n.empty()) return true;
  // Two runs of digits, each after a '-'.
  int runs = 0;
  for (std::size_t i = 0; i < n.size();) {
    if (n[i] != '-') return false;
    std::size_t j = i + 1;
    while (j < n.size() && n[j] >= '0' && n[j] <= '9') ++j;
    if (j == i + 1) return false;
    ++runs, i = j;
  }
  return runs == 2;
}

std::string lockPathOf(const std::string& path) { return path + ".lock"; }

int readPid(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  return n > 0 ? std::atoi(buf) : 0;
}

// Opens and locks `lockPath` without waiting. Returns the descriptor; -1 when another
// process holds the lock (`holder` gets its pid); -2 when the file cannot be opened.
int tryLock(const std::string& lockPath, int* holder = nullptr) {
  for (int attempt = 0; attempt < 8; ++attempt) {
    const int fd = ::open(lockPath.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return -2;
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      if (holder) *holder = readPid(fd);
      ::close(fd);
      return -1;
    }
    // Its owner may have removed the file between the open and the lock: the lock counts
    // only on the file the path names now.
    struct stat a {}, b {};
    if (::fstat(fd, &a) == 0 && ::stat(lockPath.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino)
      return fd;
    ::close(fd);
  }
  return -2;
}

void writePid(int fd) {
  const std::string s = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) == 0 && ::pwrite(fd, s.data(), s.size(), 0) < 0) {
    // The pid is for people reading the folder; the lock is what counts.
  }
}

std::string localTime(std::time_t t) {
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  return buf;
}

// <dir>/<stem>.<tag>-<n><ext> with the smallest n not taken.
std::string asideName(const std::string& path, const std::string& tag) {
  const fs::path p(path);
  for (int n = 1;; ++n) {
    fs::path q = p.parent_path() / (p.stem().string() + "." + tag + "-" + std::to_string(n) + p.extension().string());
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(q, ec))) return q.string();
  }
}

}  // namespace

std::string Recovery::stateDir() {
  const char* state = std::getenv("XDG_STATE_HOME");
  const char* home = std::getenv("HOME");
  fs::path dir = state && *state ? fs::path(state) : fs::path(home && *home ? home : ".") / ".local" / "state";
  return (dir / "blot").string();
}

Recovery::Recovery(std::string explicitPath, double intervalSeconds) : explicit_(!explicitPath.empty()), interval_(intervalSeconds) {
  struct Found {
    Orphan o;
    struct timespec mtime;
  };
  std::vector<Found> found;
  auto take = [&](const std::string& file, int fd) {
    struct stat st {};
    if (::stat(file.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
    Found f;
    f.o.path = file;
    f.o.when = localTime(st.st_mtim.tv_sec);
    f.o.lockFd = fd;
    f.o.pid = fd >= 0 ? readPid(fd) : 0;
    f.mtime = st.st_mtim;
    found.push_back(std::move(f));
    return true;
  };
  if (explicit_) {
    // 1. An explicit path: its lock is this process's, and a file already there is an orphan.
    path_ = std::move(explicitPath);
    std::error_code ec;
    if (fs::path(path_).has_parent_path()) fs::create_directories(fs::path(path_).parent_path(), ec);
    int holder = 0;
    lockFd_ = tryLock(lockPathOf(path_), &holder);
    if (lockFd_ == -1)
      throw Error("this is the recovery file of a running blot" + (holder ? " (pid " + std::to_string(holder) + ")" : std::string()) +
                      ": give another --recovery-file",
                  FileLoc{path_});
    if (lockFd_ >= 0) {
      // The file there was written by the process that held the lock last.
      const int pid = readPid(lockFd_);
      if (take(path_, -1)) found.back().o.pid = pid;
      writePid(lockFd_);
    } else {
      take(path_, -1);
    }
  } else {
    // 2. The state folder: this process's own file, and every other one whose lock is free.
    const std::string dir = stateDir();
    std::error_code ec;
    fs::create_directories(dir, ec);
    // recovery-<pid>-<start, ms since 1970>.json; a name taken (a second Recovery in this
    // process) moves on by a millisecond.
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
    for (long long k = 0; k < 1000; ++k) {
      path_ = (fs::path(dir) / ("recovery-" + std::to_string(::getpid()) + "-" + std::to_string(ms + k) + ".json")).string();
      lockFd_ = tryLock(lockPathOf(path_));
      std::error_code e2;
      if (lockFd_ == -2) break;  // the folder cannot be written: autosave will say so
      if (lockFd_ >= 0 && !fs::exists(path_, e2)) break;
      if (lockFd_ >= 0) ::close(lockFd_), lockFd_ = -1;
    }
    if (lockFd_ >= 0) writePid(lockFd_);
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string fname = it->path().filename().string(), file = it->path().string();
      bool isLock = false;
      if (!isRecoveryName(fname, isLock) || file == path_ || file == lockPathOf(path_)) continue;
      const std::string json = isLock ? file.substr(0, file.size() - 5) : file;
      std::error_code e2;
      if (isLock && fs::exists(json, e2)) continue;  // looked at with its recovery file
      const int fd = tryLock(lockPathOf(json));
      if (fd < 0) continue;  // a live window's (or not ours to touch)
      if (isLock || !take(json, fd)) {
        // A lock left without a recovery file (its process ended before it autosaved).
        ::unlink(lockPathOf(json).c_str());
        ::close(fd);
      }
    }
  }
  std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) {
    return a.mtime.tv_sec != b.mtime.tv_sec ? a.mtime.tv_sec > b.mtime.tv_sec : a.mtime.tv_nsec > b.mtime.tv_nsec;
  });
  for (Found& f : found) orphans_.push_back(std::move(f.o));
}

Recovery::~Recovery() {
  for (const Orphan& o : orphans_)
    if (o.lockFd >= 0) ::close(o.lockFd);
  if (lockFd_ >= 0) {
    ::unlink(lockPathOf(path_).c_str());
    ::close(lockFd_);
  }
}

bool Recovery::blocked() const {
  return std::any_of(orphans_.begin(), orphans_.end(), [](const Orphan& o) { return o.lockFd < 0; });
}

blobtree::Scene Recovery::load(std::size_t i) const { return blobtree::loadScene(orphans_.at(i).path); }

void Recovery::discard(std::size_t i) {
  const Orphan o = orphans_.at(i);
  orphans_.erase(orphans_.begin() + std::ptrdiff_t(i));
  ::unlink(o.path.c_str());
  if (o.lockFd >= 0) {
    ::unlink(lockPathOf(o.path).c_str());
    ::close(o.lockFd);
  }
}

void Recovery::restored(std::size_t i) {
  if (orphans_.at(i).lockFd < 0) orphans_.erase(orphans_.begin() + std::ptrdiff_t(i));
  else discard(i);
}

std::string Recovery::keepCorrupt(std::size_t i) {
  const Orphan o = orphans_.at(i);
  const std::string aside = asideName(o.path, "corrupt");
  if (std::rename(o.path.c_str(), aside.c_str()) != 0) return {};
  orphans_.erase(orphans_.begin() + std::ptrdiff_t(i));
  if (o.lockFd >= 0) {
    ::unlink(lockPathOf(o.path).c_str());
    ::close(o.lockFd);
  }
  return aside;
}

std::string Recovery::keepForLater(std::size_t i) {
  const Orphan o = orphans_.at(i);
  std::string where = o.path;
  if (o.lockFd < 0) {
    // An explicit path: the earlier work moves aside, the path is autosave's again.
    where = asideName(o.path, "kept");
    if (std::rename(o.path.c_str(), where.c_str()) != 0) return {};
  } else {
    ::close(o.lockFd);
  }
  orphans_.erase(orphans_.begin() + std::ptrdiff_t(i));
  return where;
}

void Recovery::remove() {
  std::error_code ec;
  fs::remove(path_, ec);
  written_ = false;
}

std::string Recovery::tick(const blobtree::Scene& scene, std::uint64_t revision, bool modified, double now, bool force,
                           bool* wrote) {
  if (wrote) *wrote = false;
  if (!enabled_ || blocked()) return {};
  // Nothing unsaved: no recovery file is needed any more.
  if (!modified) {
    if (written_) remove();
    savedRevision_ = revision;
    return {};
  }
  if (revision == savedRevision_ && written_) return {};
  if (!force && now - lastWrite_ < interval_) return {};
  lastWrite_ = now;
  try {
    std::error_code ec;
    fs::create_directories(fs::path(path_).parent_path(), ec);
    blobtree::saveScene(scene, path_);
    written_ = true;
    savedRevision_ = revision;
    if (wrote) *wrote = true;
  } catch (const Error& e) {
    return std::string("autosave failed: ") + e.what();
  }
  return {};
}

}  // namespace blot::app::gui
