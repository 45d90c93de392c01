#pragma once
// Which points of a spinning LiDAR's sweep lie on a surface, for the scan-to-local-map fallback (tracker.h,
// TrackerParams::lidar_surface_points): a cloud of steam or smoke gives spurious near returns at random ranges beam
// to beam, which move with the rig and would pin a scan-to-map alignment to the last pose.
#include "thermomap/io/types.h"
#include "thermomap/tracking/joint_alignment.h"

namespace thermomap {

// `points`: the sweep as lidarToCamera returned it (one point per scan point, any frame). Within 4 m of the sensor
// (where a cloud's spurious returns are) the points with a ring-to-ring normal (ringNormals, P's gaps), or with
// P.surface_near_continuity the rule used farther: those whose nearest neighbours on the same ring continue them on
// both sides (within 3 firings, 3 % of the range + 5 cm). All points when `points` does not match the scan.
CameraPoints surfacePoints(const LidarScan& scan, const CameraPoints& points, const JointParams& P);

}  // namespace thermomap
