#pragma once
// What the map view draws of a cloud, prepared off the GUI thread: a strided subsample within a point budget
// (the render cost of software OpenGL grows with the points drawn, so the budget bounds it), its scalars
// (deg C, NaN = no temperature; or height in metres) and the colour range from the whole cloud's quantiles.
// The view wraps these arrays without copying them.
#include <cstddef>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "thermomap/io/types.h"
#include "thermomap/mapping/map_types.h"

namespace thermomap::gui {

// Points drawn while a run streams its map, while the camera moves (level of detail), and at most when the
// view is still. A render costs about 0.5 us per point drawn with software OpenGL (Mesa llvmpipe under Xvfb,
// bench_gui_stall BM_MapViewRender, docs/gui.md), so the defaults keep every render in the tens of ms; the map
// view raises them when it finds a hardware OpenGL renderer. Process-wide; any thread may read them.
struct PointBudgets {
  std::size_t stream = 30000;
  std::size_t interactive = 60000;
  std::size_t still = 400000;
};
PointBudgets pointBudgets();
void setPointBudgets(const PointBudgets& b);
constexpr PointBudgets kSoftwareGlBudgets{30000, 60000, 400000};
constexpr PointBudgets kHardwareGlBudgets{500000, 1000000, 20000000};

struct DisplayCloud {
  enum class Scalar { Temperature, Height };
  Scalar scalar = Scalar::Temperature;
  std::vector<float> xyz;      // 3 floats per drawn point
  std::vector<float> scalars;  // one per drawn point
  std::size_t source_points = 0;
  std::pair<double, double> range{0, 1};  // colour range (deg C or m)

  std::size_t size() const { return scalars.size(); }
};
using DisplayCloudPtr = std::shared_ptr<const DisplayCloud>;

// Any thread. fixed_range_k: colour range in kelvin; unset = 2 % / 98 % quantiles.
DisplayCloudPtr makeDisplayCloud(const ThermoCloud& cloud, std::size_t budget,
                                 std::optional<std::pair<double, double>> fixed_range_k = std::nullopt);
// A scan coloured by height, placed with T_world_lidar when given.
DisplayCloudPtr makeDisplayScan(const LidarScan& scan, const SE3* T_world_lidar, std::size_t budget);
// A smaller subsample of a display cloud (keeps its range).
DisplayCloudPtr subsample(const DisplayCloud& cloud, std::size_t budget);

}  // namespace thermomap::gui
