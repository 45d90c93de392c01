#pragma once
// Threads around the synchronous classes: a tracking thread fed by a bounded input queue (with a worker
// thread beside it that builds the tracker's local LiDAR maps, Tracker::setBackgroundRunner), and
// AsyncKeyframeSink, a consumer thread (mapping / loop closing) behind its own bounded queue so tracking
// never waits for it (drop policy) or waits only when the queue is full (block policy, offline).
#include <atomic>
#include <functional>
#include <memory>
#include <thread>
#include <variant>

#include "thermomap/engine/bounded_queue.h"
#include "thermomap/engine/pipeline.h"

namespace thermomap {

class ThreadedPipeline {
 public:
  ThreadedPipeline(Pipeline& pipeline, std::size_t capacity, OverflowPolicy policy = OverflowPolicy::Block);
  ~ThreadedPipeline();  // stop() and join
  ThreadedPipeline(const ThreadedPipeline&) = delete;
  ThreadedPipeline& operator=(const ThreadedPipeline&) = delete;

  bool pushFrame(ThermalFramePtr frame);  // false once stopped
  bool pushScan(LidarScanPtr scan);
  void finish();   // end of stream: drains the queue, calls Pipeline::finish(), joins
  void stop();     // cancel: drops what is queued, joins (Pipeline::finish() is still called)
  std::size_t dropped() const { return queue_.dropped(); }

 private:
  using Item = std::variant<ThermalFramePtr, LidarScanPtr>;
  void run();
  void joinAll();
  Pipeline& pipeline_;
  BoundedQueue<Item> queue_;
  BoundedQueue<std::function<void()>> jobs_;  // the tracker's background jobs (local LiDAR maps)
  std::thread thread_, worker_;
  std::atomic<bool> joined_{false};
};

class AsyncKeyframeSink : public KeyframeSink {
 public:
  AsyncKeyframeSink(KeyframeSink& target, std::size_t capacity, OverflowPolicy policy = OverflowPolicy::Block);
  ~AsyncKeyframeSink() override;
  void consume(const KeyframePtr& keyframe) override;  // enqueues; returns at once unless Block and full
  void finish() override;                              // drains, target.finish(), joins
  std::size_t dropped() const { return queue_.dropped(); }

 private:
  KeyframeSink& target_;
  BoundedQueue<KeyframePtr> queue_;
  std::thread thread_;
  bool joined_ = false;
};

}  // namespace thermomap
