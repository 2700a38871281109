// The output module (blot/blobtree/output.h): a write replaces the target whole or not at all,
// keeps what the target was, and leaves no temporary files; saved scenes always load back.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "blot/blobtree/byte_sink.h"
#include "blot/blobtree/error.h"
#include "blot/blobtree/json.h"
#include "blot/blobtree/output.h"
#include "blot/blobtree/scene.h"

namespace fs = std::filesystem;
using namespace blot;
using namespace blot::blobtree;

namespace {

struct TempDir {
  fs::path dir;
  TempDir() {
    char tmpl[] = "/tmp/blot-output-XXXXXX";
    dir = ::mkdtemp(tmpl);
  }
  ~TempDir() { fs::remove_all(dir); }
  std::string operator/(const std::string& name) const { return (dir / name).string(); }
  // Temporary files of writes left in the folder.
  int temporaries() const {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename().string().find(".blot-") != std::string::npos) ++n;
    return n;
  }
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void put(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// In a death-test child: a 4 KiB file-size limit, then a 1 MiB write; exits 3 after printing
// the error, 0 if the write went through. _exit, not exit: the forked child must not run the
// exit-time handlers (LeakSanitizer's check hangs in a forked child under the sanitizer build).
[[noreturn]] void writeUnderFileSizeLimit(const std::string& path, bool streamed = false) {
  ::signal(SIGXFSZ, SIG_IGN);
  struct rlimit lim {};
  lim.rlim_cur = lim.rlim_max = 4096;
  ::setrlimit(RLIMIT_FSIZE, &lim);
  try {
    if (streamed)
      writeFileAtomicStreamed(path, [](ByteSink& out) { out.append(std::string(3 << 20, 'x')); });
    else
      writeFileAtomic(path, std::string(1 << 20, 'x'));
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    ::_exit(3);
  }
  ::_exit(0);
}

}  // namespace

TEST(Output, WritesAndReplaces) {
  TempDir t;
  writeFileAtomic(t / "a.txt", "first");
  EXPECT_EQ(slurp(t / "a.txt"), "first");
  writeFileAtomic(t / "a.txt", "second, longer");
  EXPECT_EQ(slurp(t / "a.txt"), "second, longer");
  EXPECT_EQ(t.temporaries(), 0);
}

TEST(Output, AFailingWriterOrCheckLeavesTheOldFile) {
  TempDir t;
  put(t / "a.vdb", "old");
  EXPECT_THROW(writeFileAtomicWith(t / "a.vdb", [](const std::string&) { throw Error("encoder failed"); }), Error);
  EXPECT_EQ(slurp(t / "a.vdb"), "old");
  // The writer succeeds but the read-back check does not.
  EXPECT_THROW(writeFileAtomicWith(
                   t / "a.vdb", [](const std::string& tmp) { put(tmp, "cut off"); },
                   [](const std::string&) { throw Error("does not read back"); }),
               Error);
  EXPECT_EQ(slurp(t / "a.vdb"), "old");
  // A writer that writes nothing is a failed write.
  EXPECT_THROW(writeFileAtomicWith(t / "a.vdb", [](const std::string&) {}), Error);
  EXPECT_EQ(slurp(t / "a.vdb"), "old");
  EXPECT_EQ(t.temporaries(), 0);
}

TEST(Output, AFileSizeLimitIsAWriteError) {
  // setrlimit(RLIMIT_FSIZE) makes write(2) fail with EFBIG past the limit, as a full disk
  // fails with ENOSPC: the error must be reported and the old file kept. In a child process,
  // so the limit does not reach the rest of the tests.
  TempDir t;
  put(t / "big.bin", "old");
  const std::string path = t / "big.bin";
  EXPECT_EXIT(writeUnderFileSizeLimit(path),
      ::testing::ExitedWithCode(3), "big.bin: cannot write: File too large");
  EXPECT_EQ(slurp(t / "big.bin"), "old");
  EXPECT_EQ(t.temporaries(), 0);
}

// Bytes 0, 1, ..., 250, 0, 1, ...: a pattern in which a lost, doubled or reordered chunk shows.
std::string pattern(std::size_t n) {
  std::string s(n, '\0');
  for (std::size_t i = 0; i < n; ++i) s[i] = char(i % 251);
  return s;
}

// Streams `bytes` through every way into a sink: single bytes, room/advance, short and long
// appends (longer than the sink's buffer).
void streamPattern(ByteSink& out, const std::string& bytes) {
  std::size_t i = 0, step = 0;
  while (i < bytes.size()) {
    const std::size_t n = std::min(bytes.size() - i, std::size_t(1) << (step++ % 23));
    switch (step % 3) {
      case 0:
        for (std::size_t k = 0; k < n; ++k) out.put(bytes[i + k]);
        break;
      case 1:
        if (n <= 64) {
          std::memcpy(out.room(64), bytes.data() + i, n);
          out.advance(n);
          break;
        }
        [[fallthrough]];
      default: out.append(bytes.data() + i, n);
    }
    i += n;
  }
}

TEST(Output, StreamedWritesAreExact) {
  TempDir t;
  const std::string bytes = pattern((5 << 20) + 12345);  // several of the writer's chunks
  put(t / "a.bin", "old");
  writeFileAtomicStreamed(t / "a.bin", [&](ByteSink& out) {
    streamPattern(out, bytes);
    EXPECT_EQ(out.size(), bytes.size());
  });
  EXPECT_EQ(slurp(t / "a.bin"), bytes);
  // Again, with the thread's buffer reused, and with a nested write inside the encoder.
  writeFileAtomicStreamed(t / "a.bin", [&](ByteSink& out) {
    out.append("head ");
    writeFileAtomicStreamed(t / "b.bin", [&](ByteSink& inner) { streamPattern(inner, bytes); });
    out.append("tail");
  });
  EXPECT_EQ(slurp(t / "a.bin"), "head tail");
  EXPECT_EQ(slurp(t / "b.bin"), bytes);
  // An empty stream is an empty file, as writeFileAtomic of an empty string.
  writeFileAtomicStreamed(t / "c.bin", [](ByteSink&) {});
  EXPECT_EQ(slurp(t / "c.bin"), "");
  // A StringSink collects the same bytes.
  StringSink s;
  streamPattern(s, bytes);
  EXPECT_EQ(s.take(), bytes);
  EXPECT_EQ(t.temporaries(), 0);
}

TEST(Output, AStreamedWriteThatFailsLeavesTheOldFile) {
  // The encoder fails after megabytes have reached the temporary file.
  TempDir t;
  put(t / "a.stl", "old");
  EXPECT_THROW(writeFileAtomicStreamed(t / "a.stl",
                                       [](ByteSink& out) {
                                         out.append(pattern(4 << 20));
                                         throw Error("encoder failed");
                                       }),
               Error);
  EXPECT_EQ(slurp(t / "a.stl"), "old");
  EXPECT_EQ(t.temporaries(), 0);
  // A write error part-way (the file-size limit, as a full disk) names the file.
  const std::string path = t / "a.stl";
  EXPECT_EXIT(writeUnderFileSizeLimit(path, true), ::testing::ExitedWithCode(3), "a.stl: cannot write: File too large");
  EXPECT_EQ(slurp(t / "a.stl"), "old");
  EXPECT_EQ(t.temporaries(), 0);
}

TEST(Output, SigtermDuringAWriteRemovesTheTemporaryFile) {
  TempDir t;
  put(t / "a.vdb", "old");
  EXPECT_EXIT(writeFileAtomicWith(t / "a.vdb",
                                  [](const std::string& tmp) {
                                    put(tmp, "half");
                                    ::raise(SIGTERM);
                                  }),
              ::testing::KilledBySignal(SIGTERM), "");
  EXPECT_EQ(slurp(t / "a.vdb"), "old");
  EXPECT_EQ(t.temporaries(), 0);
}

TEST(Output, KeepsModeAndWritesThroughSymlinks) {
  TempDir t;
  put(t / "real.txt", "old");
  ::chmod((t / "real.txt").c_str(), 0640);
  fs::create_directory(t.dir / "sub");
  fs::create_symlink("../real.txt", t.dir / "sub" / "link.txt");
  writeFileAtomic(t / "sub/link.txt", "new");
  EXPECT_TRUE(fs::is_symlink(t.dir / "sub" / "link.txt"));
  EXPECT_EQ(slurp(t / "real.txt"), "new");
  struct stat st {};
  ASSERT_EQ(::stat((t / "real.txt").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
  // A dangling link creates the file it names.
  fs::create_symlink("made.txt", t.dir / "dangling.txt");
  writeFileAtomic(t / "dangling.txt", "made");
  EXPECT_EQ(slurp(t / "made.txt"), "made");
  // A cycle of links is an error naming the path.
  fs::create_symlink("loop2", t.dir / "loop1");
  fs::create_symlink("loop1", t.dir / "loop2");
  EXPECT_THROW(writeFileAtomic(t / "loop1", "x"), Error);
}

TEST(Output, ReportsASplitHardLink) {
  TempDir t;
  put(t / "a.txt", "old");
  fs::create_hard_link(t.dir / "a.txt", t.dir / "b.txt");
  std::string note;
  setOutputNoteHandler([&](const std::string& s) { note = s; });
  writeFileAtomic(t / "a.txt", "new");
  setOutputNoteHandler([](const std::string& s) { std::fprintf(stderr, "blot: %s\n", s.c_str()); });
  EXPECT_NE(note.find("had 2 hard links"), std::string::npos) << note;
  EXPECT_EQ(slurp(t / "b.txt"), "old");
  EXPECT_EQ(slurp(t / "a.txt"), "new");
}

TEST(Output, RefusesDirectoriesAndDevices) {
  TempDir t;
  fs::create_directory(t.dir / "d");
  try {
    writeFileAtomic(t / "d", "x");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
  EXPECT_THROW(writeFileAtomic("/dev/null", "x"), Error);
  EXPECT_THROW(writeFileAtomic("", "x"), Error);
}

TEST(Output, SameFileThroughLinks) {
  TempDir t;
  put(t / "in.json", "{}");
  fs::create_symlink("in.json", t.dir / "sym.json");
  fs::create_hard_link(t.dir / "in.json", t.dir / "hard.json");
  EXPECT_TRUE(sameFile(t / "in.json", t / "sym.json"));
  EXPECT_TRUE(sameFile(t / "in.json", t / "hard.json"));
  EXPECT_TRUE(sameFile(t / "in.json", (t.dir / "." / "in.json").string()));
  EXPECT_FALSE(sameFile(t / "in.json", t / "missing.json"));
  EXPECT_THROW(refuseOutputOverInput(t / "sym.json", t / "in.json", "blot sketch"), Error);
  EXPECT_NO_THROW(refuseOutputOverInput(t / "out.json", t / "in.json", "blot sketch"));
}

TEST(Output, SavedCamerasLoadBack) {
  TempDir t;
  // A camera that framed a radius-1e6 part at 1e6 with a narrow field of view: clamped, it
  // keeps its direction and the file loads back.
  Scene s;
  s.camera.target = {1e6, 0, 0};
  s.camera.eye = {1e6, 0, 5e9};
  s.camera.fov = 5;
  EXPECT_THROW(saveScene(s, t / "far.json"), Error);  // beyond the range: not saved
  EXPECT_FALSE(fs::exists(t / "far.json"));
  s.camera = clampCamera(s.camera);
  EXPECT_LE(std::abs(s.camera.eye.z), kMaxCameraCoordinate);
  EXPECT_NEAR(s.camera.eye.x, 1e6, 1e-6);
  EXPECT_GT(s.camera.eye.z, 1e8);
  saveScene(s, t / "far.json");
  Scene back = loadScene(t / "far.json");
  EXPECT_EQ(back.camera.eye.z, s.camera.eye.z);
}

TEST(Output, ReadingNamesWhatItCannotRead) {
  auto message = [](const std::string& path) {
    try {
      (void)readTextFile(path, 1 << 20);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(message("").find("cannot open '': the file name is empty"), std::string::npos);
  EXPECT_NE(message("/dev/null").find("character device"), std::string::npos) << message("/dev/null");
  EXPECT_NE(message("/proc/self/mem").find("/proc/self/mem: cannot read"), std::string::npos)
      << message("/proc/self/mem");
  // /proc files report a size of 0 but have contents.
  EXPECT_FALSE(readTextFile("/proc/self/status", 1 << 20).empty());
}

TEST(Json, StringsAreValidUtf8WithoutNul) {
  auto error = [](std::string_view text) {
    try {
      (void)json::parse(text, "t.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error("{\"name\": \"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80\"}"), "");
  EXPECT_NE(error("{\"name\": \"a\xff\"}").find("t.json:1:12: invalid UTF-8"), std::string::npos)
      << error("{\"name\": \"a\xff\"}");
  EXPECT_NE(error("{\"name\": \"\xc3(\"}").find("invalid UTF-8"), std::string::npos);
  EXPECT_NE(error("{\"name\": \"\xc0\xaf\"}").find("invalid UTF-8"), std::string::npos);     // overlong '/'
  EXPECT_NE(error("{\"name\": \"\xed\xa0\x80\"}").find("invalid UTF-8"), std::string::npos); // a surrogate
  EXPECT_NE(error("{\"name\": \"\xe2\x82\"}").find("invalid UTF-8"), std::string::npos);     // cut off
  // A NUL is a valid JSON string character (strings round-trip), but not in a node's name.
  EXPECT_EQ(error("{\"name\": \"a\\u0000b\"}"), "");
  try {
    (void)parseScene(R"({"format": "blot-scene", "version": 1, "root": {"type": "point", "name": "a\u0000b"}})", "n.json");
    ADD_FAILURE() << "a NUL in a name was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("n.json:1:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("NUL"), std::string::npos) << e.what();
  }
}
