// Output files: the one way every command, the modeler and Python write a file.
//
// A file is written whole to a temporary file in the target's folder, checked (every write,
// fsync and the size on disk; optionally by reading it back), and only then renamed over
// the target, so a failure at any point (a full disk, a killed process, a check that fails)
// leaves the old file as it was. The replacement keeps what the target was: a symlink is
// written through to the file it names, the file's mode (and owner, where allowed) is kept,
// and splitting a hard link is reported. Temporary files are removed when the process gets
// SIGINT or SIGTERM, and ones left by a killed process are removed by the next write to the
// same target.
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace blot::blobtree {

// Writes `contents` to `path` atomically. Throws blot::Error naming `path`; the target is
// untouched on failure.
void writeFileAtomic(const std::string& path, std::string_view contents);

// For encoders that write a file by name (OpenVDB): `write(tmp)` writes the temporary file
// `tmp` and `verify(tmp)` (optional) reads it back and throws if it is not what was meant.
// Then it is synced and renamed over `path` as above.
void writeFileAtomicWith(const std::string& path, const std::function<void(const std::string& tmp)>& write,
                         const std::function<void(const std::string& tmp)>& verify = {});

// The file an output path writes to: `path` with its symlinks followed (also a dangling one,
// to the file it would create). Relative links are taken from the link's folder.
std::string resolveOutputPath(const std::string& path);

// Whether two paths name the same existing file (device and inode, so also through
// symlinks and hard links).
bool sameFile(const std::string& a, const std::string& b);

// Throws blot::Error at `output` when it is the same file as `input` ("`what` would
// overwrite its own input"), before anything is read or written.
void refuseOutputOverInput(const std::string& output, const std::string& input, const std::string& what);

// Removes the temporary files of writes still under way in this process (async-signal-safe:
// for a signal handler of the program's own that exits the process).
void removePendingOutputs() noexcept;

// Where notes about a write go (a hard link that was split): stderr by default.
void setOutputNoteHandler(std::function<void(const std::string&)> handler);

}  // namespace blot::blobtree
