// blot vdb: the field as an OpenVDB narrow-band level set (polygonize/vdb_export.h).
//   blot vdb SCENE -o OUT.vdb [--resolution N] [-q]
// N is the number of voxels along the longest side of the scene's bounds (8..2048, default
// 128). On success one summary line goes to stdout (unless -q); a progress bar goes to stderr
// only when stderr is a terminal. Errors throw blot::Error (main prints "blot: FILE: message");
// nothing is written to OUT on failure.
//
// The work is done by the blot-vdb program in this executable's folder (app/vdb/blot_vdb.cpp),
// which alone links OpenVDB: blot parses the arguments (for its help and its errors), then
// replaces itself with blot-vdb and the same arguments, so the exit status, the output and
// signals are blot-vdb's.
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "blot/blobtree/error.h"
#include "commands.h"
#include "vdb_args.h"

namespace blot::app {

namespace {

// blot-vdb beside the running executable (/proc/self/exe: the build tree and an installation
// alike, wherever blot was started from).
std::string vdbHelperPath() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec)
    throw Error(std::string("blot vdb runs ") + kVdbHelperName +
                " from blot's folder, but that folder is unknown (/proc/self/exe: " + ec.message() + ")");
  return (self.parent_path() / kVdbHelperName).string();
}

// The helper's command line for the parsed arguments: every option spelled out, the scene
// after "--" (so that a name starting with '-' stays a name).
std::vector<std::string> helperArgs(const VdbArgs& a) {
  auto text = [](double v) {
    char buf[32];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
  };
  std::vector<std::string> args = {"--output", a.out, "--resolution", std::to_string(a.resolution),
                                   "--frame", std::to_string(a.frame), "--timeout", text(scriptTimeout())};
  if (a.allowEmpty) args.push_back("--allow-empty");
  if (a.quiet) args.push_back("--quiet");
  args.push_back("--");
  args.push_back(a.scene);
  return args;
}

// Replaces this process with blot-vdb and `args`; returns only by throwing, when it cannot.
int runVdbHelper(const std::vector<std::string>& args) {
  const std::string helper = vdbHelperPath();
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(helper.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  // What this process printed must come out before the helper's output.
  std::fflush(stdout);
  std::fflush(stderr);
  ::execv(helper.c_str(), argv.data());
  const int err = errno;
  throw Error("blot vdb needs " + std::string(kVdbHelperName) + ", the OpenVDB exporter installed beside blot, and cannot run " +
              helper + ": " + std::strerror(err) + " (rebuild or reinstall blot)");
}

}  // namespace

void addVdbCommand(CLI::App& app, Action& action) {
  auto a = std::make_shared<VdbArgs>();
  auto* cmd = app.add_subcommand("vdb", "Write the field as an OpenVDB narrow-band level set (.vdb)");
  addVdbOptions(cmd, *a);
  cmd->callback([a, &action] { action = [a] { return runVdbHelper(helperArgs(*a)); }; });
}

}  // namespace blot::app
