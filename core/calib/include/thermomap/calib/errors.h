#pragma once
#include <stdexcept>

namespace thermomap {

// The calibration cannot be solved from what was given (too few views, degenerate poses, no board
// in the LiDAR data, ...). The message says what is missing and what to record instead.
class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The operator cancelled a detection pass or a solve (a progress callback returned "stop"). Nothing was
// produced; callers discard what they had started.
class CalibrationCancelled : public std::runtime_error {
 public:
  CalibrationCancelled() : std::runtime_error("calibration cancelled") {}
};

}  // namespace thermomap
