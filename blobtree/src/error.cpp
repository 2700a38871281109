#include "blot/blobtree/error.h"

namespace blot {

std::string FileLoc::str() const {
  std::string s = file;
  if (line > 0) {
    if (!s.empty()) s.push_back(':');
    s.append(std::to_string(line));
    if (column > 0) {
      s.push_back(':');
      s.append(std::to_string(column));
    }
  }
  return s;
}

static std::string withLocation(const std::string& message, const FileLoc& loc) {
  std::string where = loc.str();
  return where.empty() ? message : where + ": " + message;
}

Error::Error(std::string message, FileLoc loc)
    : std::runtime_error(withLocation(message, loc)), message_(std::move(message)),
      loc_(std::move(loc)) {}

}  // namespace blot
