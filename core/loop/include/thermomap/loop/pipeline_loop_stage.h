#pragma once
// The engine hook for loop closing, header-only so tm_loop does not link tm_engine (the module arrows point
// engine -> loop): a KeyframeSink that feeds LoopCloser (wrap it in AsyncKeyframeSink so tracking never
// waits) and a PipelineListener that records, per frame, its reference keyframe, so that every frame's
// pose can be corrected afterwards (frame poses are stored relative to their keyframe).
//
//   auto vocab = std::make_shared<Vocabulary>(Vocabulary::load(defaultVocabularyPath()));
//   LoopClosingStage loop(calibration, vocab);
//   AsyncKeyframeSink async(loop, capacity, OverflowPolicy::Block);
//   pipeline.addKeyframeSink(&async);  pipeline.addListener(&loop);
//   ... run ...
//   loop.correctedTrajectory(summary.trajectory); loop.writeLoopsCsv(dir + "/loops.csv");
//   report: loop.reportFields() (loops_detected, loops_accepted, loops_rejected, loop_ms_median).
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "thermomap/engine/pipeline.h"
#include "thermomap/loop/loop_closer.h"

namespace thermomap {

class LoopClosingStage : public KeyframeSink, public PipelineListener {
 public:
  LoopClosingStage(const RigCalibration& calibration, std::shared_ptr<const Vocabulary> vocabulary,
                   const LoopClosingParams& params = {})
      : closer_(calibration, std::move(vocabulary), params) {}

  // KeyframeSink (the loop-closing thread when wrapped in AsyncKeyframeSink).
  void consume(const KeyframePtr& keyframe) override { closer_.addKeyframe(keyframe); }
  void finish() override { closer_.finish(); }

  // PipelineListener (the tracking thread): remember each frame's reference keyframe.
  void onFrameTracked(const FrameTrackedEvent& ev) override {
    std::lock_guard<std::mutex> lock(mutex_);
    const int ref = ev.result.new_keyframe ? ev.result.new_keyframe->id : ev.result.reference_keyframe;
    reference_.push_back({ev.result.stamp_ns, ref});
  }

  LoopCloser& closer() { return closer_; }
  const LoopCloser& closer() const { return closer_; }

  // Every frame of the summary's trajectory moved with its reference keyframe's correction.
  std::vector<PipelineSummary::StampedPose> correctedTrajectory(
      const std::vector<PipelineSummary::StampedPose>& trajectory) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<PipelineSummary::StampedPose> out = trajectory;
    std::size_t j = 0;
    for (auto& p : out) {
      while (j < reference_.size() && reference_[j].first < p.stamp_ns) ++j;
      const int ref = j < reference_.size() && reference_[j].first == p.stamp_ns ? reference_[j].second : -1;
      p.T_world_cam = closer_.correctFramePose(ref, p.T_world_cam);
    }
    return out;
  }

  void writeLoopsCsv(const std::string& path) const { closer_.writeLoopsCsv(path); }

  // The report keys of the loop-closing issue.
  std::vector<std::pair<std::string, double>> reportFields() const {
    const LoopStats s = closer_.stats();
    return {{"loops_detected", double(s.detected)},
            {"loops_accepted", double(s.accepted)},
            {"loops_rejected", double(s.rejected)},
            {"loop_ms_median", s.medianMs()},
            {"loop_keyframes", double(s.keyframes)},
            {"loop_cpu_ms", s.cpu_ms}};
  }

 private:
  LoopCloser closer_;
  mutable std::mutex mutex_;
  std::vector<std::pair<std::int64_t, int>> reference_;  // (stamp, reference keyframe) per tracked frame
};

}  // namespace thermomap
