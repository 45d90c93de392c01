#pragma once
// The engine hook for the map store, header-only so tm_mapping does not link tm_engine/tm_tracking (the module
// arrows point engine -> mapping; the same pattern as loop/pipeline_loop_stage.h): a KeyframeSink that hands
// each tracking keyframe (pose, raw frame, the whole deskewed LiDAR sweep) to a MapStoreWriter, one transaction
// per keyframe. Wrap it in AsyncKeyframeSink so tracking never waits for PNG encoding and SQLite.
//
//   MapStoreWriter writer(out_dir, session, calibration, parameters);
//   MapStoreSink sink(writer);
//   AsyncKeyframeSink async(sink, capacity, OverflowPolicy::Block);
//   pipeline.addKeyframeSink(&async);
//   ... run ...
//   writer.finish(trajectory, final_keyframe_poses, loop_edges);
#include "thermomap/engine/pipeline.h"
#include "thermomap/mapping/map_store_writer.h"

namespace thermomap {

// A tracking keyframe as the map store keeps it. Keyframes made during a LiDAR outage have no sweep of their
// own (their depth was propagated from earlier keyframes, whose points are in the map already): no points.
inline KeyframeData toKeyframeData(const Keyframe& kf) {
  KeyframeData d;
  d.id = kf.id;
  d.stamp_ns = kf.stamp_ns;
  d.T_world_cam = kf.T_world_cam;
  if (kf.raw) d.frame = *kf.raw;
  if (kf.sweep) d.points_cam = *kf.sweep;
  return d;
}

class MapStoreSink : public KeyframeSink {
 public:
  explicit MapStoreSink(MapStoreWriter& writer) : writer_(writer) {}
  void consume(const KeyframePtr& keyframe) override {
    if (keyframe) writer_.addKeyframe(toKeyframeData(*keyframe));
  }

 private:
  MapStoreWriter& writer_;
};

}  // namespace thermomap
