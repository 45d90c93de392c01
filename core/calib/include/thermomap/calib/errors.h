#pragma once
#include <stdexcept>

namespace thermomap {

// The calibration cannot be solved from what was given (too few views, degenerate poses, no board
// in the LiDAR data, ...). The message says what is missing and what to record instead.
class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace thermomap
