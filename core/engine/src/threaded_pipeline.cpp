#include "thermomap/engine/threaded_pipeline.h"

namespace thermomap {

ThreadedPipeline::ThreadedPipeline(Pipeline& pipeline, std::size_t capacity, OverflowPolicy policy)
    : pipeline_(pipeline), queue_(capacity, policy) {
  thread_ = std::thread([this] { run(); });
}

ThreadedPipeline::~ThreadedPipeline() { stop(); }

bool ThreadedPipeline::pushFrame(ThermalFramePtr frame) { return queue_.push(Item(std::move(frame))); }
bool ThreadedPipeline::pushScan(LidarScanPtr scan) { return queue_.push(Item(std::move(scan))); }

void ThreadedPipeline::run() {
  while (auto item = queue_.pop()) {
    if (auto* f = std::get_if<ThermalFramePtr>(&*item)) pipeline_.pushFrame(*f);
    else pipeline_.pushScan(std::get<LidarScanPtr>(*item));
  }
  pipeline_.finish();
}

void ThreadedPipeline::finish() {
  queue_.close();
  if (!joined_.exchange(true) && thread_.joinable()) thread_.join();
}

void ThreadedPipeline::stop() {
  queue_.abort();
  if (!joined_.exchange(true) && thread_.joinable()) thread_.join();
}

AsyncKeyframeSink::AsyncKeyframeSink(KeyframeSink& target, std::size_t capacity, OverflowPolicy policy)
    : target_(target), queue_(capacity, policy) {
  thread_ = std::thread([this] {
    while (auto kf = queue_.pop()) target_.consume(*kf);
  });
}

AsyncKeyframeSink::~AsyncKeyframeSink() {
  queue_.close();
  if (!joined_ && thread_.joinable()) thread_.join();
}

void AsyncKeyframeSink::consume(const KeyframePtr& keyframe) { queue_.push(keyframe); }

void AsyncKeyframeSink::finish() {
  queue_.close();
  if (!joined_ && thread_.joinable()) thread_.join();
  joined_ = true;
  target_.finish();
}

}  // namespace thermomap
