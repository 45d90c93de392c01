#pragma once
// Running thermomap-cli from a test: the command line, its exit code and its output file.
// THERMOMAP_CLI is the CLI's path (a compile definition of the test).
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace thermomap::testutil {

// Runs `thermomap-cli ARGS` with stdout and stderr to `log`; the exit code, or -1 when it did not exit.
inline int cli(const std::string& args, const std::filesystem::path& log) {
  const std::string cmd = std::string(THERMOMAP_CLI) + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace thermomap::testutil
