#pragma once
// Measurement tools on one raw thermal frame, as thermography software offers them (FLIR Thermal Studio's
// spot, box, polygon and line): which pixels a tool covers, their temperatures through the camera's
// radiometry with the tool's own emissivity and reflected temperature, min / max / mean / area, the line's
// temperature profile, and the difference between two tools. No Qt: the GUI's thermal view and
// `thermomap-cli measure` call the same functions, so both give the same numbers.
//
// Image coordinates: pixel (i, j) covers [i, i+1) x [j, j+1); its centre is (i + 0.5, j + 0.5).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "thermomap/geometry/radiometry.h"
#include "thermomap/io/types.h"

namespace thermomap::inspect {

enum class ImageToolKind { Spot, Box, Polygon, Line };
const char* imageToolKindName(ImageToolKind k);  // "spot", "box", "polygon", "line"

struct ImagePoint {
  double x = 0, y = 0;
  friend bool operator==(const ImagePoint& a, const ImagePoint& b) { return a.x == b.x && a.y == b.y; }
};

// Per-tool object parameters; unset = the camera's (a Planck camera's own emissivity and reflected
// temperature; for a temperature-linear camera, a black body).
struct ToolObject {
  std::optional<double> emissivity;        // (0, 1]
  std::optional<double> reflected_temp_k;  // reflected apparent temperature
  bool any() const { return emissivity || reflected_temp_k; }
};

struct ImageTool {
  ImageToolKind kind = ImageToolKind::Box;
  // Spot: {centre} (the pixel containing it, and a square of spot_size_px around it).
  // Box: {top-left corner, bottom-right corner} in pixel indices, both inclusive.
  // Polygon: the vertices (>= 3); a pixel belongs to it when its centre is inside (even-odd rule).
  // Line: {start, end}; sampled once per pixel of length, nearest pixel.
  std::vector<ImagePoint> points;
  int spot_size_px = 3;  // odd: 1 = one pixel, 3 = a 3x3 spot meter
  ToolObject object;

  static ImageTool spot(double x, double y, int size_px = 3);
  static ImageTool box(int x, int y, int w, int h);  // w x h pixels from (x, y)
  static ImageTool polygon(std::vector<ImagePoint> vertices);
  static ImageTool line(ImagePoint a, ImagePoint b);
  // Moves every point by (dx, dy) pixels.
  void translate(double dx, double dy);
};

// Pixel indices (y * width + x) a tool covers inside a width x height frame, in scan order (a line: in
// sample order, repeated pixels kept so the profile has one sample per step).
std::vector<std::size_t> toolPixels(const ImageTool& tool, int width, int height);

// The radiometry a tool measures with: the camera's, with the tool's object parameters applied in radiance
// space (a Planck camera: its raw-space emissivity / reflected-temperature correction; a temperature-linear
// camera: ObjectParameters on the apparent temperature, as `export --emissivity` does).
void toolKelvin(const Radiometry& camera, const ToolObject& object, const std::uint16_t* counts, float* kelvin,
                std::size_t n);

struct ToolStats {
  int pixels = 0;  // finite temperatures among the covered pixels (the area, for spot / box / polygon)
  double min_k = 0, max_k = 0, mean_k = 0;
  ImagePoint min_at, max_at;  // pixel centres of the extremes
};

struct LineProfile {
  std::vector<double> distance_px;  // from the start along the line
  std::vector<double> temp_k;       // NaN where a sample has no temperature
  std::vector<ImagePoint> at;       // centre of the sampled pixel
};

struct ToolReading {
  ToolStats stats;
  LineProfile profile;  // Line only
};

// Throws InputError when the tool is malformed (a box with w or h < 1, a polygon with < 3 vertices, a line
// without two points, emissivity outside (0, 1]) or the frame is empty.
ToolReading measureTool(const ThermalFrame& frame, const Radiometry& camera, const ImageTool& tool);

// ΔT between two readings: a's mean minus b's mean (a spot's mean is its value), in kelvin.
double deltaTK(const ToolReading& a, const ToolReading& b);

// Counts of the finite values in `bins` equal bins over [lo_k, hi_k] (values outside are left out).
std::vector<int> temperatureHistogram(const float* temp_k, std::size_t n, double lo_k, double hi_k, int bins);

// "x,y[,size]" (spot), "x,y,w,h" (box), "x1,y1,x2,y2" (line) in pixel indices (a spot and a line go through
// the pixels' centres); "x1,y1,x2,y2,x3,y3,..." (polygon, >= 3 vertices) in image coordinates.
// Throws InputError naming `what` and the value.
ImageTool parseImageTool(ImageToolKind kind, std::string_view text, const std::string& what);

}  // namespace thermomap::inspect
