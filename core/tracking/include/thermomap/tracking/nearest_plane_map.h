#pragma once
// A local LiDAR map for point-to-plane matching by nearest neighbour, as a plain scan-to-local-map ICP does it
// (KISS-ICP, Open3D's point-to-plane ICP with estimated normals; docs/tracking-joint.md, session 8).
//
// The voxel-plane map (lidar_icp.h) keeps a voxel only where its points form one thin plane of 2-D extent
// (0.5 / 1.5 m voxels, <= 3 cm thick). That drops what a corridor's axis is seen by: door frames, recesses,
// edges and corners, and the floor and ceiling rings. Here the map is the recent sweeps downsampled to one
// point (the centroid) per voxel_m voxel, each with a normal from the PCA of its nearest `normal_max_nn`
// neighbours within `normal_radius_m`, and a query point is matched to its nearest map point within radius_m.
#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "thermomap/tracking/cell_table.h"
#include "thermomap/tracking/lidar_icp.h"

namespace thermomap {

struct NearestMapParams {
  double voxel_m = 0.25;          // downsampling of the map (the peer's 0.25 m)
  double normal_radius_m = 1.0;   // neighbourhood of a map point's normal ...
  int normal_max_nn = 20;         // ... at most this many nearest neighbours (the peer's KDTreeSearchParamHybrid)
  double radius_m = 0.3;          // a query point's nearest map point must be this close
};

class NearestPlaneMap : public PlaneMatcher {
 public:
  NearestPlaneMap(const CameraPoints& points, const NearestMapParams& params);
  ~NearestPlaneMap() override;
  // The normals that queries at `points` (in the map's frame) reach: match's nearest point with a normal, for
  // each. A normal is otherwise computed at its first query; this computes ahead, on another thread, those of
  // the queries the tracker is about to make (the local-map worker runs it on a frame's sweep at the predicted
  // pose while the frame is tracked: docs/tracking-speed.md, session 14). Safe to run on one thread while another
  // matches: each normal is claimed by whichever thread reaches it first and computed once, by the same function
  // of the same map points, so the matches are the same whoever computed it and when. Returns early once `stop`
  // is set. Returns the number of normals it computed.
  std::size_t computeNormalsAhead(const std::vector<Eigen::Vector3f>& points,
                                  const std::atomic<bool>* stop = nullptr) const;
  // The map points with a normal (computes every normal; the tracker never needs this).
  std::size_t planes() const override;
  // The nearest map point with a normal within radius_m. One thread at a time (besides computeNormalsAhead): a
  // point's normal is computed the first time a query needs it and kept (a frame's queries reach a few thousand
  // of the map's ~50 k points).
  bool match(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double min_cos, Eigen::Vector3d& centre,
             Eigen::Vector3d& normal) const override;
  void prefetch(const Eigen::Vector3d& p, int stage) const override;

  // A spatial hash of points in cells of `cell` metres; visits the 2x2x2 cells nearest a point, which hold every
  // point within cell / 2 of it.
  struct Grid {
    float cell = 1, inv = 1;
    CellTable cells;                                            // cell key -> index into `spans`
    std::vector<std::pair<std::uint32_t, std::uint32_t>> spans;  // [begin, end) in order
    std::vector<std::uint32_t> order;
    void build(const std::vector<Eigen::Vector3f>& pts, float cell_m);
    template <class F>
    void near(const Eigen::Vector3f& p, F&& f) const;
  };

 private:
  // A normal's neighbour candidate: its squared distance and index (compared as a std::pair of them, the order
  // the normal's nearest neighbours are selected in) and its position.
  struct Candidate {
    float d2;
    std::uint32_t i;
    Eigen::Vector3f p;
  };
  struct NormalScratch {
    std::vector<Candidate> cand;
    std::vector<std::pair<float, std::uint32_t>> kept;  // squared distance, position in wide_'s order
    std::vector<float> d2;
    std::vector<std::uint32_t> none;
  };
  std::int64_t blockKey(const Eigen::Vector3f& p) const;
  // The normal of down_[i] (PCA of its nearest neighbours), computed unless known; false if it has none.
  bool normalOf(std::uint32_t i, NormalScratch& scratch, Eigen::Vector3f& normal) const;
  bool computeNormal(std::uint32_t i, NormalScratch& scratch, Eigen::Vector3f& normal) const;

  NearestMapParams P_;
  std::vector<Eigen::Vector3f> down_;  // the map downsampled (centroid per voxel_m)
  Grid wide_;                          // cells of 2 * normal_radius_m, for the normals
  std::vector<float> wide_x_, wide_y_, wide_z_;  // down_ in wide_'s order (a cell's points read contiguously)
  // Per point: its normal not computed yet, being computed, computed, or none (too few neighbours).
  enum : std::uint8_t { kUnknown = 0, kHas = 1, kNone = 2, kBusy = 3 };
  std::unique_ptr<std::atomic<std::uint8_t>[]> state_;
  mutable std::vector<Eigen::Vector3f> nrm_;  // written only by the thread that claimed the point, before kHas
  mutable NormalScratch scratch_;             // of the matching thread
  // Matching: each block of 2x2x2 cells of 2 * radius_m (keyed by its lowest cell) lists the points of its cells,
  // copied contiguously, so that a query is one lookup and one scan (the 2x2x2 cells whose centre is nearest
  // the query hold every point within radius_m).
  struct Entry {
    Eigen::Vector3f p;
    std::uint32_t i;
  };
  // The entry in [first, last) nearest `p` within radius_m whose normal is not known to be missing and that is
  // not in `none` (null if there is none): the search match and computeNormalsAhead share.
  const Entry* nearestCandidate(const Entry* first, const Entry* last, const Eigen::Vector3f& p,
                                const std::vector<std::uint32_t>& none) const;
  float inv_match_ = 1;
  BasicCellTable<std::pair<std::uint32_t, std::uint32_t>> blocks_;  // block key -> [begin, end) in entries_
  std::vector<Entry> entries_;
};

}  // namespace thermomap
