#pragma once
// Shared by the core/sensors tests: one small simulated session per test program, and waiting helpers.
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>

#include "thermomap/sim/session_sim.h"

namespace thermomap::testutil {

// A 2 s campus-loop session at 320x256 (60 frames, ~1500 VLP-16 packets), simulated once per program.
inline const std::string& smallSession() {
  static const std::string dir = [] {
    const auto base = std::filesystem::temp_directory_path() / ("tm_sensors_" + std::to_string(::getpid()));
    std::filesystem::create_directories(base);
    static const std::string keep = base.string();
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(keep, ec);
    });
    sim::SimOptions o;
    o.scene = "campus-loop";
    o.fast = true;
    o.duration_s = 2.0;
    return sim::simulateSession(o, (base / "session").string()).output;
  }();
  return dir;
}

inline std::filesystem::path scratch(const std::string& name) {
  const auto p = std::filesystem::path(smallSession()).parent_path() / name;
  std::filesystem::remove_all(p);
  return p;
}

// Polls `done` every 10 ms for up to `timeout_s`; true when it became true.
inline bool waitFor(const std::function<bool()>& done, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

}  // namespace thermomap::testutil
