#pragma once
// Gap filling of the TSDF (private to tm_mapping): unobserved runs of voxels along the axis lines of the
// volume that are bounded on both ends by observed band voxels of one and the same plane get the signed
// distance interpolated between the two ends (linear: exact for a plane). Where a VLP-16 cannot reach - the
// floor around the walker, between the lowest ring from behind and from ahead - the floor is then closed
// between the parts it did see, when both sides agree on the plane. tsdf.cpp rejects every run that a LiDAR
// ray crosses (an opening it looked through: a doorway, a gap between buildings) and every run connected to
// such a run through filled voxels (runsNotCrossed, rejectConnected).
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tsdf_volume.h"

namespace thermomap::detail {

struct GapRun {
  std::int32_t line[3];  // voxel coordinates of the first unobserved voxel
  std::uint8_t axis;
  std::uint16_t length;  // unobserved voxels along +axis
  float sdf0, sdf1;      // signed distances of the observed voxels just before and just after the run
};

struct GapParams {
  float min_weight = 1.f;
  float max_gap_m = 3.0f;    // longest run filled
  float band_m = 0.15f;      // the ends must be band voxels: |sdf| below this
  float max_cos_axis = 0.5f; // the run must lie within 30 deg of the ends' plane (|n . axis| below this)
  float min_cos_normals = 0.7f;  // the two ends' normals agree within 45 deg (corners blur them)
  float max_slope_error = 0.15f;  // the distance's slope from end to end matches each end's normal within this
                                  // (about 9 deg: the ends lie on one plane)
};

// Every run of unobserved voxels (weight below min_weight, or no block) along the x, y and z lines of the
// volume whose two ends pass the tests of GapParams.
std::vector<GapRun> findGapRuns(const Volume& vol, const GapParams& p);

// Adds each run's interpolated signed distances to `fill` (weight 1 per run through a voxel: the mean where
// runs of several axes cross). keep: which runs to take (empty = all).
void addGapRuns(const std::vector<GapRun>& runs, const std::vector<char>& keep, Volume& fill);

// Runs that pass near a voxel a LiDAR ray crossed on the inside: within the 3x3x3 cells of cell_voxels around
// it. A ray's evidence of free space covers a footprint like a hit's (the rings are 2 deg apart: a run between
// two rings that both crossed the opening is as open as they are).
std::vector<char> runsNotCrossed(const std::vector<GapRun>& runs, const std::vector<std::array<int, 3>>& crossed,
                                 int cell_voxels);

// A hole is open or closed as a whole: every run whose voxels connect (6-neighbours among the voxels of `fill`)
// to a voxel of a dropped run is dropped too (the top of a doorway no ray reached is as open as its middle).
void rejectConnected(const std::vector<GapRun>& runs, const Volume& fill, std::vector<char>& keep);

// Writes the filled voxels into `vol` where it has less than min_weight: the interpolated distance with
// weight min_weight. Returns the number of voxels written.
std::size_t applyFill(const Volume& fill, float min_weight, Volume& vol);

}  // namespace thermomap::detail
