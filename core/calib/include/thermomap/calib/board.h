#pragma once
// The calibration target: a chessboard whose inner-corner grid sits on a rigid rectangular board.
// Board frame: origin at the first inner corner, x along the columns, y along the rows, z = 0 on the
// board surface and pointing away from the viewer when the board faces the camera.
#include <string>
#include <vector>

#include <Eigen/Core>

namespace thermomap {

struct BoardSpec {
  int cols = 6;             // inner corners along x
  int rows = 5;             // inner corners along y
  double square_m = 0.1;    // edge of one square
  // Physical board outline (the rigid plate the LiDAR sees). 0 means "the outer squares only"
  // ((cols+1) x (rows+1) squares). The grid is centred on the plate unless offsets are given.
  double board_width_m = 0;
  double board_height_m = 0;

  int cornerCount() const { return cols * rows; }
  // Inner-corner positions in the board frame, row-major (row 0 first), z = 0.
  std::vector<Eigen::Vector3d> objectPoints() const;
  // Plate outline (4 corners, board frame, z = 0), in order around the rectangle.
  std::vector<Eigen::Vector3d> outline() const;
  double plateWidth() const { return board_width_m > 0 ? board_width_m : (cols + 1) * square_m; }
  double plateHeight() const { return board_height_m > 0 ? board_height_m : (rows + 1) * square_m; }
};

// "6x5" -> cols 6, rows 5. Throws InputError naming `what` (e.g. "--board") when malformed.
BoardSpec parseBoardSize(const std::string& text, double square_m, const std::string& what = "--board");

}  // namespace thermomap
