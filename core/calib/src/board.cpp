#include "thermomap/calib/board.h"

#include <cstdlib>

#include "thermomap/io/types.h"

namespace thermomap {

std::vector<Eigen::Vector3d> BoardSpec::objectPoints() const {
  std::vector<Eigen::Vector3d> p;
  p.reserve(std::size_t(cornerCount()));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) p.emplace_back(c * square_m, r * square_m, 0.0);
  return p;
}

std::vector<Eigen::Vector3d> BoardSpec::outline() const {
  const double cx = 0.5 * (cols - 1) * square_m, cy = 0.5 * (rows - 1) * square_m;
  const double hw = 0.5 * plateWidth(), hh = 0.5 * plateHeight();
  return {{cx - hw, cy - hh, 0}, {cx + hw, cy - hh, 0}, {cx + hw, cy + hh, 0}, {cx - hw, cy + hh, 0}};
}

BoardSpec parseBoardSize(const std::string& text, double square_m, const std::string& what) {
  BoardSpec b;
  const auto x = text.find_first_of("xX");
  auto bad = [&](const std::string& why) {
    return InputError(what + " '" + text + "': " + why + " (expected COLSxROWS inner corners, e.g. 6x5)");
  };
  if (x == std::string::npos) throw bad("no 'x'");
  char* end = nullptr;
  const std::string a = text.substr(0, x), c = text.substr(x + 1);
  long cols = std::strtol(a.c_str(), &end, 10);
  if (a.empty() || *end) throw bad("columns not a number");
  long rows = std::strtol(c.c_str(), &end, 10);
  if (c.empty() || *end) throw bad("rows not a number");
  if (cols < 3 || rows < 3 || cols > 100 || rows > 100) throw bad("each count must be 3..100");
  if (!(square_m > 0) || square_m > 10) throw InputError("square size " + std::to_string(square_m) +
                                                         " m: expected a positive size in metres");
  b.cols = int(cols);
  b.rows = int(rows);
  b.square_m = square_m;
  return b;
}

}  // namespace thermomap
