#include "thermomap/engine/threaded_pipeline.h"

namespace thermomap {

ThreadedPipeline::ThreadedPipeline(Pipeline& pipeline, std::size_t capacity, OverflowPolicy policy)
    : pipeline_(pipeline), queue_(capacity, policy), jobs_(4, OverflowPolicy::Block) {
  worker_ = std::thread([this] {
    while (auto job = jobs_.pop()) (*job)();
  });
  pipeline_.tracker().setBackgroundRunner([this](std::function<void()> job) { jobs_.push(std::move(job)); });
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
  joinAll();
}

void ThreadedPipeline::stop() {
  queue_.abort();
  joinAll();
}

void ThreadedPipeline::joinAll() {
  if (joined_.exchange(true)) return;
  if (thread_.joinable()) thread_.join();
  // The tracker builds its own maps from now on; the jobs already queued still run (a job holds only its inputs).
  pipeline_.tracker().setBackgroundRunner({});
  jobs_.close();
  if (worker_.joinable()) worker_.join();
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
