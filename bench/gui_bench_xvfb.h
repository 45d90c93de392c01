#pragma once
// The GUI benchmarks need a real xcb window and OpenGL: without a display, each runs itself again under a
// private Xvfb (xvfb-run), once.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace thermomap::bench {

inline void reexecUnderXvfb(int argc, char** argv, const char* program) {
  if (std::getenv("DISPLAY") || std::getenv("THERMOMAP_BENCH_XVFB")) return;
  setenv("THERMOMAP_BENCH_XVFB", "1", 1);
  std::vector<char*> args = {const_cast<char*>("xvfb-run"), const_cast<char*>("-a"), const_cast<char*>("-s"),
                             const_cast<char*>("-screen 0 1600x1000x24")};
  for (int i = 0; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  execvp("xvfb-run", args.data());
  std::perror((std::string(program) + ": xvfb-run (no DISPLAY)").c_str());
  std::exit(1);
}

}  // namespace thermomap::bench
