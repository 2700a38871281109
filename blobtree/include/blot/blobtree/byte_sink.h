// Streamed output files: encoders that write a file in chunks instead of building it whole in
// memory (the mesh encoders: a 545 k-triangle mesh is 27 MB of STL, 52 MB of OBJ). The bytes go
// through a ByteSink, a fixed buffer handed on whenever it fills: to the temporary file of an
// atomic write (writeFileAtomicStreamed, with every check of output.h's writeFileAtomic), or
// to a string (StringSink).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <string_view>

namespace blot::blobtree {

// Where a streaming encoder puts its bytes: a fixed buffer that is handed on (to a file, or
// to a string) each time it fills, so that a file of any size never sits whole in memory.
// The fast paths are inline; only a full buffer calls the sink's drain(). Not thread-safe:
// one encoder writes to one sink.
class ByteSink {
 public:
  ByteSink(const ByteSink&) = delete;
  ByteSink& operator=(const ByteSink&) = delete;

  // Appends bytes (of any length).
  void append(const void* data, std::size_t n) {
    if (n <= std::size_t(end_ - cur_)) {
      std::memcpy(cur_, data, n);
      cur_ += n;
    } else {
      appendLong(static_cast<const char*>(data), n);
    }
  }
  void append(std::string_view s) { append(s.data(), s.size()); }
  void put(char c) {
    if (cur_ == end_) flush();
    *cur_++ = c;
  }
  // Room for `n` bytes at the cursor (n at most capacity()); the caller writes up to `n`
  // bytes there and keeps `k` of them with advance(k).
  char* room(std::size_t n) {
    if (std::size_t(end_ - cur_) < n) flush();
    return cur_;
  }
  void advance(std::size_t k) { cur_ += k; }
  // Bytes appended so far (drained and buffered).
  std::uint64_t size() const { return drained_ + std::uint64_t(cur_ - begin_); }
  std::size_t capacity() const { return std::size_t(end_ - begin_); }
  // Hands the buffered bytes to drain() and empties the buffer.
  void flush();

 protected:
  // The sink writes into [begin, end), which the derived class owns.
  ByteSink(char* begin, char* end) : begin_(begin), cur_(begin), end_(end) {}
  ~ByteSink() = default;
  virtual void drain(std::string_view bytes) = 0;

 private:
  void appendLong(const char* data, std::size_t n);
  char* begin_;
  char* cur_;
  char* end_;
  std::uint64_t drained_ = 0;
};

// A ByteSink that collects everything in a string (for encoders asked for the bytes).
class StringSink final : public ByteSink {
 public:
  StringSink() : ByteSink(buf_, buf_ + sizeof buf_) {}
  // The bytes appended, buffered ones included; the sink is empty afterwards.
  std::string take() {
    flush();
    return std::move(out_);
  }
  void reserve(std::size_t n) { out_.reserve(n); }

 private:
  void drain(std::string_view bytes) override { out_.append(bytes); }
  char buf_[1 << 16];
  std::string out_;
};

// Writes the file that `encode` streams into its sink, atomically and with the same checks
// as writeFileAtomic (the size on disk must be the number of bytes encoded). The bytes go to
// the temporary file in chunks of a buffer reused from one write to the next (per thread). An
// exception from `encode` (or a failed write, thrown as blot::Error naming `path`) leaves the
// target untouched and is rethrown.
void writeFileAtomicStreamed(const std::string& path, const std::function<void(ByteSink&)>& encode);

}  // namespace blot::blobtree
