// Helpers for tests of positioned error messages: texts with an '@' marker where the error is
// expected, and a runner that insists on a blot::Error.
#pragma once

#include <gtest/gtest.h>

#include <optional>
#include <stdexcept>
#include <string>

#include "blot/blobtree/error.h"

namespace blot::test {

// A text with one '@' marking where the error is expected: the marker is removed and its
// line and column (1-based, in code points; the texts here are ASCII) are remembered.
struct Marked {
  std::string text;
  int line = 0, column = 0;
};

inline Marked mark(const std::string& withMarker) {
  Marked m;
  auto at = withMarker.find('@');
  EXPECT_NE(at, std::string::npos) << "test text without an @ marker";
  EXPECT_EQ(withMarker.find('@', at + 1), std::string::npos) << "two @ markers";
  m.text = withMarker;
  if (at == std::string::npos) return m;
  m.text.erase(at, 1);
  m.line = 1, m.column = 1;
  for (std::size_t i = 0; i < at; ++i) {
    if (withMarker[i] == '\n') ++m.line, m.column = 1;
    else ++m.column;
  }
  return m;
}

// Runs f, which must throw blot::Error; any other outcome is a test failure.
template <class F>
std::optional<Error> errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "an exception other than blot::Error escaped: " << e.what();
    return std::nullopt;
  } catch (...) {
    ADD_FAILURE() << "a non-std exception escaped";
    return std::nullopt;
  }
  ADD_FAILURE() << "no error was thrown";
  return std::nullopt;
}

// f must throw blot::Error whose message holds `part` and names `place` (a file name and
// its ':', say).
template <class F>
void expectErrorWith(F&& f, const std::string& part, const std::string& place) {
  const auto err = errorOf(f);
  ASSERT_TRUE(err);
  const std::string msg = err->what();
  EXPECT_NE(msg.find(part), std::string::npos) << "got: " << msg;
  EXPECT_NE(msg.find(place), std::string::npos) << "no location in: " << msg;
}

}  // namespace blot::test
