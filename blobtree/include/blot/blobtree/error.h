// User and data errors for Blot: a typed exception that carries where the problem is (a file,
// line and column when known) and what to do about it. Programmer errors are not reported
// this way; they are checks.
#pragma once

#include <stdexcept>
#include <string>

namespace blot {

// Where in an input a problem was found. Line and column are 1-based; 0 means unknown.
struct FileLoc {
  std::string file;
  int line = 0;
  int column = 0;

  // "FILE:LINE:COL", "FILE:LINE", "FILE" or "" depending on what is known.
  std::string str() const;
};

// An error in user input (a scene file, an edit request, a stroke). what() is the full
// message "FILE:LINE:COL: message"; message() is the part after the location.
class Error : public std::runtime_error {
 public:
  explicit Error(std::string message, FileLoc loc = {});

  const std::string& message() const { return message_; }
  const FileLoc& location() const { return loc_; }

 private:
  std::string message_;
  FileLoc loc_;
};

}  // namespace blot
