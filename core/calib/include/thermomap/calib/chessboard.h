#pragma once
// Chessboard detection on raw thermal frames (14/16-bit counts) and on 8-bit images.
// Thermal boards are low contrast and unevenly heated, so detection runs a cascade: a robust
// percentile stretch, then local contrast enhancement (CLAHE), then the inverted image, each with the
// sector-based detector (findChessboardCornersSB), the slower exhaustive search last. Once a board is
// found the stretch is re-fitted to the counts under the board and the corners are refined to
// sub-pixel accuracy on that re-stretched image.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "thermomap/calib/board.h"
#include "thermomap/io/types.h"

namespace thermomap {

// A grey image of any bit depth (8-bit images are stored widened to 16 bits).
struct GrayImage {
  int width = 0, height = 0;
  int bits = 16;                       // significant bits: 8 for 8-bit sources, 14/16 for raw thermal
  std::vector<std::uint16_t> pixels;   // row-major
  bool empty() const { return pixels.empty(); }
  static GrayImage fromFrame(const ThermalFrame& f);
  static GrayImage fromGray8(const std::uint8_t* data, int width, int height);
};

// Reads an 8-bit or 16-bit image file (PNG, TIFF, JPEG, ...). Colour images are converted to grey.
// Throws InputError naming the file.
GrayImage loadGrayImage(const std::string& path);

struct ChessboardDetectorOptions {
  double stretch_low_percentile = 1.0;    // robust range for the 16 -> 8 bit stretch
  double stretch_high_percentile = 99.0;
  double clahe_clip = 3.0;
  int clahe_tiles = 8;
  bool try_inverted = true;
  bool try_exhaustive = true;             // CALIB_CB_EXHAUSTIVE as the last resort (slow)
  bool sb_accuracy = true;                // CALIB_CB_ACCURACY (3x slower; cornerSubPix refines either way)
  // Search on an image scaled by this factor first (e.g. 0.5 for streams: 4x faster), then at full
  // resolution; corners are always refined at full resolution.
  double search_scale = 1.0;
  bool refine_subpixel = true;            // cornerSubPix on the board-fitted stretch
  // cornerSubPix may not move a corner further than this fraction of the local square size; larger
  // moves mean it slid to a neighbouring edge and the detector's own position is kept.
  double max_subpixel_shift_fraction = 0.15;
};

struct ChessboardDetection {
  bool found = false;
  std::vector<Eigen::Vector2d> corners;  // row-major as BoardSpec::objectPoints, pixels
  std::string method;                    // which stage of the cascade found it, e.g. "stretch", "clahe+inv"
  double sharpness = 0;                  // OpenCV's edge sharpness estimate (px, lower is sharper), 0 if n/a
  // Board-fitted stretch range (raw counts) that the refinement used.
  double stretch_low = 0, stretch_high = 0;
};

class ChessboardDetector {
 public:
  explicit ChessboardDetector(const BoardSpec& board, const ChessboardDetectorOptions& options = {});
  ChessboardDetection detect(const GrayImage& image) const;
  ChessboardDetection detect(const ThermalFrame& frame) const { return detect(GrayImage::fromFrame(frame)); }
  const BoardSpec& board() const { return board_; }

 private:
  BoardSpec board_;
  ChessboardDetectorOptions options_;
};

// 8-bit rendering of a raw image with the given percentile stretch (for display and debugging).
std::vector<std::uint8_t> stretchTo8Bit(const GrayImage& image, double low_percentile, double high_percentile);

}  // namespace thermomap
