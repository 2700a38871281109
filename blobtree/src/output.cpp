#include "blot/blobtree/output.h"
#include "blot/blobtree/byte_sink.h"

#include <dirent.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <random>

#include "blot/blobtree/error.h"

namespace blot::blobtree {

namespace fs = std::filesystem;

namespace {

// ---- Temporary files of writes under way, for the signal handler --------------------------
// A fixed table of paths, so that the handler only reads memory and calls unlink(2). A slot
// is Free, being Filled by the writer, or Ready (the handler may remove its file).
constexpr int kSlots = 64;
enum SlotState : int { Free = 0, Filling = 1, Ready = 2 };
struct PendingSlot {
  std::atomic<int> state{Free};
  char path[PATH_MAX];
};
PendingSlot gPending[kSlots];

struct sigaction gPrevInt, gPrevTerm;
std::once_flag gInstallOnce;

void onTerminatingSignal(int sig) {
  removePendingOutputs();
  // Then what the signal would have done without us (the default: end the process).
  sigaction(sig, sig == SIGINT ? &gPrevInt : &gPrevTerm, nullptr);
  raise(sig);
}

// Takes SIGINT and SIGTERM only where nobody else handles them (a program with handlers of its
// own calls removePendingOutputs() from them).
void installSignalCleanup() {
  std::call_once(gInstallOnce, [] {
    for (int sig : {SIGINT, SIGTERM}) {
      struct sigaction cur {};
      if (sigaction(sig, nullptr, &cur) != 0) continue;
      if ((cur.sa_flags & SA_SIGINFO) || cur.sa_handler != SIG_DFL) continue;
      struct sigaction sa {};
      sa.sa_handler = onTerminatingSignal;
      sigemptyset(&sa.sa_mask);
      sigaction(sig, &sa, sig == SIGINT ? &gPrevInt : &gPrevTerm);
    }
  });
}

// Registers a temporary file for removal on a signal; -1 when the table is full (the file is
// then only removed by the next write's stale-file sweep).
int registerPending(const std::string& path) {
  installSignalCleanup();
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = Free;
    if (gPending[i].state.compare_exchange_strong(expected, Filling)) {
      std::memcpy(gPending[i].path, path.c_str(), path.size() + 1);
      gPending[i].state.store(Ready);
      return i;
    }
  }
  return -1;
}

void unregisterPending(int slot) {
  if (slot >= 0) gPending[slot].state.store(Free);
}

// ---- Names --------------------------------------------------------------------------------
// A temporary file is ".NAME.blot-PID-RANDOM.tmp" beside its target: in the same folder, so
// that rename() replaces the target in one step, and with the writer's process id, so that
// a later write can tell a killed writer's leftovers from a live writer's file.
std::string tempPrefix(const fs::path& target) { return "." + target.filename().string() + ".blot-"; }

void removeStaleTemporaries(const fs::path& dir, const fs::path& target) {
  const std::string prefix = tempPrefix(target);
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  while (dirent* e = ::readdir(d)) {
    std::string_view n(e->d_name);
    if (n.size() <= prefix.size() || n.compare(0, prefix.size(), prefix) != 0) continue;
    if (n.size() < 4 || n.substr(n.size() - 4) != ".tmp") continue;
    long pid = std::strtol(e->d_name + prefix.size(), nullptr, 10);
    if (pid <= 0 || pid == long(::getpid())) continue;
    // Only a writer that no longer runs: its file can never be completed.
    if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;
    ::unlink((dir / std::string(n)).c_str());
  }
  ::closedir(d);
}

std::function<void(const std::string&)>& noteHandler() {
  static std::function<void(const std::string&)> h = [](const std::string& s) {
    std::fprintf(stderr, "blot: %s\n", s.c_str());
  };
  return h;
}

[[noreturn]] void fail(const std::string& what, int err, const std::string& path) {
  throw Error(what + ": " + std::strerror(err), FileLoc{path});
}

// Writes all of `data` to `fd`, retrying short writes and EINTR; returns 0 or an errno.
int writeAll(int fd, std::string_view data) {
  std::size_t done = 0;
  while (done < data.size()) {
    ssize_t w = ::write(fd, data.data() + done, data.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (w == 0) return EIO;
    done += std::size_t(w);
  }
  return 0;
}

// The temporary-file-and-rename protocol. `fill(fd, tmp)` writes the contents (through `fd`,
// or by name and then returns); `*expectedSize` (or -1), read after `fill` returns, is checked
// against the file on disk.
void replaceAtomicallyImpl(const std::string& path, const std::function<void(int fd, const std::string& tmp)>& fill,
                           const long long* expectedSizeAfterFill,
                           const std::function<void(const std::string&)>& verify) {
  if (path.empty()) throw Error("no output file name given");
  const fs::path target(resolveOutputPath(path));
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");

  // What the target is now, to keep its mode and owner and to refuse what is not a file.
  struct stat old {};
  const bool existed = ::stat(target.c_str(), &old) == 0;
  if (existed && S_ISDIR(old.st_mode)) throw Error("cannot write: is a directory", FileLoc{path});
  if (existed && !S_ISREG(old.st_mode))
    throw Error("cannot write: not a regular file (a device, pipe or socket)", FileLoc{path});

  removeStaleTemporaries(dir, target);
  std::random_device rd;
  const std::string tmp = (dir / (tempPrefix(target) + std::to_string(::getpid()) + "-" +
                                  std::to_string(rd()) + ".tmp")).string();
  // 0666 under the umask, as any new file; an existing target's mode is copied below.
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) fail("cannot write", errno, path);
  const int slot = registerPending(tmp);
  auto abandon = [&](int closeFd) {
    if (closeFd >= 0) ::close(closeFd);
    ::unlink(tmp.c_str());
    unregisterPending(slot);
  };

  try {
    fill(fd, tmp);
  } catch (...) {
    abandon(fd);
    throw;
  }
  const long long expectedSize = *expectedSizeAfterFill;
  // The data must be on the disk before the rename makes it the target: fsync reports the
  // delayed write errors (a full disk on many file systems shows only here).
  if (::fsync(fd) != 0) {
    int err = errno;
    abandon(fd);
    fail("cannot write", err, path);
  }
  struct stat now {};
  if (::fstat(fd, &now) != 0) {
    int err = errno;
    abandon(fd);
    fail("cannot write", err, path);
  }
  if ((expectedSize >= 0 && now.st_size != expectedSize) || (expectedSize < 0 && now.st_size == 0)) {
    abandon(fd);
    throw Error("cannot write: the file on disk is " + std::to_string(now.st_size) + " bytes, not the " +
                    (expectedSize >= 0 ? std::to_string(expectedSize) : std::string("non-zero number of")) +
                    " bytes written (is the disk full?)",
                FileLoc{path});
  }
  if (existed) {
    (void)::fchmod(fd, old.st_mode & 07777);
    // Keeping another user's ownership needs privileges: without them the file is ours.
    if (old.st_uid != now.st_uid || old.st_gid != now.st_gid) (void)::fchown(fd, old.st_uid, old.st_gid);
  }
  if (::close(fd) != 0) {
    int err = errno;
    abandon(-1);
    fail("cannot write", err, path);
  }
  if (verify) {
    try {
      verify(tmp);
    } catch (...) {
      abandon(-1);
      throw;
    }
  }
  if (std::rename(tmp.c_str(), target.c_str()) != 0) {
    int err = errno;
    abandon(-1);
    fail("cannot replace the file", err, path);
  }
  unregisterPending(slot);
  // The rename itself is durable once the folder is synced.
  if (int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
  if (existed && old.st_nlink > 1)
    noteHandler()(path + ": had " + std::to_string(old.st_nlink) +
                  " hard links; it is now a new file, and its other links keep the old contents");
}

void replaceAtomically(const std::string& path, const std::function<void(int fd, const std::string& tmp)>& fill,
                       long long expectedSize, const std::function<void(const std::string&)>& verify) {
  replaceAtomicallyImpl(path, fill, &expectedSize, verify);
}

// For a fill that counts its bytes as it goes: `total` is the size to check once it is done.
void replaceAtomicallyCounted(const std::string& path,
                              const std::function<void(int fd, const std::string& tmp)>& fill,
                              const std::uint64_t& total) {
  long long expected = -1;
  replaceAtomicallyImpl(
      path,
      [&](int fd, const std::string& tmp) {
        fill(fd, tmp);
        expected = static_cast<long long>(total);
      },
      &expected, {});
}

}  // namespace

void removePendingOutputs() noexcept {
  for (auto& s : gPending)
    if (s.state.load() == Ready) ::unlink(s.path);
}

void setOutputNoteHandler(std::function<void(const std::string&)> handler) {
  noteHandler() = handler ? std::move(handler) : [](const std::string&) {};
}

std::string resolveOutputPath(const std::string& path) {
  fs::path p(path);
  // A bounded number of hops, as the kernel's own limit (ELOOP) for a cycle of links.
  for (int hop = 0; hop < 40; ++hop) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p.string();
    std::error_code ec;
    fs::path link = fs::read_symlink(p, ec);
    if (ec) return p.string();
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  throw Error("cannot write: too many levels of symbolic links", FileLoc{path});
}

bool sameFile(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  if (a.empty() || b.empty() || ::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void refuseOutputOverInput(const std::string& output, const std::string& input, const std::string& what) {
  if (sameFile(output, input))
    throw Error(what + " would overwrite its own input " + input + "; choose another output file",
                FileLoc{output});
}

void writeFileAtomic(const std::string& path, std::string_view contents) {
  replaceAtomically(
      path,
      [&](int fd, const std::string&) {
        if (int err = writeAll(fd, contents)) fail("cannot write", err, path);
      },
      static_cast<long long>(contents.size()), {});
}

void writeFileAtomicWith(const std::string& path, const std::function<void(const std::string& tmp)>& write,
                         const std::function<void(const std::string& tmp)>& verify) {
  replaceAtomically(path, [&](int, const std::string& tmp) { write(tmp); }, -1, verify);
}

void ByteSink::flush() {
  if (cur_ == begin_) return;
  const std::string_view bytes(begin_, std::size_t(cur_ - begin_));
  // Empty first: a drain that throws leaves no bytes to hand on twice.
  cur_ = begin_;
  drained_ += bytes.size();
  drain(bytes);
}

void ByteSink::appendLong(const char* data, std::size_t n) {
  // Fill the buffer, hand it on, and repeat; the tail stays buffered.
  while (n > 0) {
    if (cur_ == end_) flush();
    const std::size_t k = std::min(n, std::size_t(end_ - cur_));
    std::memcpy(cur_, data, k);
    cur_ += k, data += k, n -= k;
  }
}

namespace {

// The chunk a streamed write hands to the kernel at a time: large enough that the syscalls
// cost nothing next to the encoding, small enough to stay in the L2/L3 cache while it fills.
constexpr std::size_t kStreamChunk = std::size_t(1) << 20;

// A sink that writes its chunks to the temporary file. The buffer is the thread's own and
// outlives the write, so a process that writes many files allocates (and page-faults) it once;
// a nested write on the same thread (an encoder that writes another file) gets a fresh one.
class FileSink final : public ByteSink {
 public:
  FileSink(int fd, const std::string& path, char* buf) : ByteSink(buf, buf + kStreamChunk), fd_(fd), path_(path) {}

 private:
  void drain(std::string_view bytes) override {
    // (Starting each chunk's write-back at once with sync_file_range did not make the final
    // fsync shorter on the measured machine, and slowed the encoder: the disk is the limit.)
    if (int err = writeAll(fd_, bytes)) fail("cannot write", err, path_);
  }
  int fd_;
  const std::string& path_;
};

struct StreamBuffer {
  std::unique_ptr<char[]> bytes;
  bool busy = false;
};

}  // namespace

void writeFileAtomicStreamed(const std::string& path, const std::function<void(ByteSink&)>& encode) {
  // The thread's chunk buffer, or a fresh one when a write on this thread already holds it.
  thread_local StreamBuffer tls;
  std::unique_ptr<char[]> own;
  char* buf;
  if (!tls.busy) {
    if (!tls.bytes) tls.bytes = std::make_unique_for_overwrite<char[]>(kStreamChunk);
    buf = tls.bytes.get();
    tls.busy = true;
  } else {
    own = std::make_unique_for_overwrite<char[]>(kStreamChunk);
    buf = own.get();
  }
  struct Release {
    StreamBuffer& tls;
    bool held;
    ~Release() {
      if (held) tls.busy = false;
    }
  } release{tls, !own};

  // The size is known only once the encoder is done: the protocol checks it after the fill.
  std::uint64_t total = 0;
  replaceAtomicallyCounted(
      path,
      [&](int fd, const std::string&) {
        FileSink sink(fd, path, buf);
        encode(sink);
        sink.flush();
        total = sink.size();
      },
      total);
}

}  // namespace blot::blobtree
