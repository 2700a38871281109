// The checks a command makes on its output before writing it (commands.h). Writing itself
// goes through blot/blobtree/output.h, which keeps the old file on any failure.
#include <algorithm>
#include <cctype>
#include <filesystem>

#include "blot/blobtree/error.h"
#include "blot/blobtree/output.h"
#include "commands.h"

namespace blot::app {

bool hasExtension(const std::string& path, const std::string& ext) {
  std::string e = std::filesystem::path(path).extension().string();
  if (e.size() != ext.size()) return false;
  return std::equal(e.begin(), e.end(), ext.begin(),
                    [](char a, char b) { return std::tolower((unsigned char)a) == std::tolower((unsigned char)b); });
}

void requireOutputExtension(const std::string& out, const std::string& ext, const std::string& command) {
  if (!hasExtension(out, ext))
    throw Error("the output of " + command + " must be a " + ext + " file", FileLoc{out});
}

void refuseOutputOverInputs(const std::string& out, std::initializer_list<std::string> inputs,
                            const std::string& command) {
  for (const std::string& in : inputs)
    if (!in.empty()) blobtree::refuseOutputOverInput(out, in, command);
}

void refuseEmptyResult(bool empty, const std::string& what, const std::string& out, bool allowEmpty) {
  if (empty && !allowEmpty)
    throw Error("not written: " + what + " (the old file, if any, is kept; --allow-empty writes it anyway)",
                FileLoc{out});
}

}  // namespace blot::app
