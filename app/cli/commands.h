#pragma once
// thermomap-cli commands. Each command lives in its own cmd_*.cpp and registers a CLI11 subcommand
// through a static CommandRegistrar, so adding a command touches no shared file. A command's
// callback stores its exit code in g_exit_code. Exit codes: 0 success, 2 usage error, 3 unreadable
// or invalid input (message on stderr names the file and the reason), 4 processing failed.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace thermomap::cli {

enum ExitCode : int { kOk = 0, kUsage = 2, kBadInput = 3, kFailed = 4 };

// Set by a command's callback; returned by main after parsing.
extern int g_exit_code;

using AddCommandFn = std::function<void(CLI::App&)>;
struct CommandRegistrar {
  // `order` sorts the commands in --help (info 10, scan 20, simulate 30, calibrate 40, run 50, eval 60,
  // export 70, vocab 80).
  CommandRegistrar(int order, AddCommandFn add);
};

// Runs fn, mapping InputError to kBadInput and other std::exceptions to kFailed, with the message on
// stderr, and stores the result in g_exit_code.
void guarded(const std::string& command, const std::function<int()>& fn);

}  // namespace thermomap::cli
