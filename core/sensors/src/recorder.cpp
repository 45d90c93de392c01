// Recording on its own thread behind a bounded queue (see recorder.h).
#include "thermomap/sensors/recorder.h"

#include <yaml-cpp/yaml.h>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <condition_variable>
#include <ctime>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;

namespace thermomap {

namespace {

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}

std::string recordingYaml(const RecorderOptions& o) {
  YAML::Emitter y;
  y << YAML::Comment("ThermoMap recording in progress: what `thermomap-cli recover` needs to finish it");
  y << YAML::BeginMap;
  y << YAML::Key << "format" << YAML::Value << "thermomap-recording";
  y << YAML::Key << "version" << YAML::Value << 1;
  y << YAML::Key << "name" << YAML::Value << o.info.name;
  y << YAML::Key << "created_by" << YAML::Value << o.info.created_by;
  y << YAML::Key << "thermal_model" << YAML::Value << o.info.thermal_model;
  y << YAML::Key << "width" << YAML::Value << o.info.width;
  y << YAML::Key << "height" << YAML::Value << o.info.height;
  y << YAML::Key << "thermal_rate_hz" << YAML::Value << o.info.thermal_rate_hz;
  y << YAML::Key << "lidar_model" << YAML::Value << o.info.lidar_model;
  y << YAML::Key << "lidar_rate_hz" << YAML::Value << o.info.lidar_rate_hz;
  y << YAML::Key << "lidar_port" << YAML::Value << o.info.lidar_port;
  y << YAML::Key << "camera" << YAML::Value << o.camera_description;
  y << YAML::Key << "lidar" << YAML::Value << o.lidar_description;
  y << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

}  // namespace

struct SessionRecorder::Impl {
  RecorderOptions opt;
  std::unique_ptr<SessionWriter> writer;
  struct Packet {
    std::vector<std::uint8_t> payload;
    std::int64_t stamp_ns;
    int port;
  };
  struct Item {
    ThermalFramePtr frame;
    std::unique_ptr<Packet> packet;
  };
  mutable std::mutex m;
  std::condition_variable cv, drained;
  std::deque<Item> q;
  RecorderStats st;
  std::vector<std::string> drops;   // drops.csv rows
  std::vector<std::string> events;  // events.csv rows
  bool lists_dirty = false;
  bool stop = false, busy = false;
  std::thread thread;
  bool finished = false;

  void drop(const std::string& kind, std::uint64_t index, std::int64_t stamp, const std::string& reason) {
    // Called with m held.
    if (drops.size() < 1000000)
      drops.push_back(kind + "," + std::to_string(index) + "," + std::to_string(stamp) + "," + reason);
    lists_dirty = true;
  }

  void writeLists() {
    std::string d = "kind,index,stamp_ns,reason\n", e = "stamp_ns,event\n";
    {
      std::lock_guard<std::mutex> lk(m);
      for (const auto& r : drops) d += r + "\n";
      for (const auto& r : events) e += r + "\n";
      lists_dirty = false;
    }
    writer->addTextFile("drops.csv", d);
    writer->addTextFile("events.csv", e);
  }

  void raisePriority() {
    const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
    if (opt.raise_priority) ::setpriority(PRIO_PROCESS, tid, -10);  // refused without CAP_SYS_NICE: unchanged
    errno = 0;
    const int nice = ::getpriority(PRIO_PROCESS, tid);
    std::lock_guard<std::mutex> lk(m);
    st.writer_nice = errno ? 0 : nice;
  }

  void run() {
    raisePriority();
    auto last_lists = std::chrono::steady_clock::now();
    for (;;) {
      Item it;
      {
        std::unique_lock<std::mutex> lk(m);
        cv.wait_for(lk, std::chrono::milliseconds(500), [&] { return stop || !q.empty(); });
        if (q.empty()) {
          busy = false;
          drained.notify_all();
          if (stop) break;
          if (!lists_dirty) continue;
        } else {
          it = std::move(q.front());
          q.pop_front();
          if (it.frame) --st.queued_frames;
          else --st.queued_packets;
          busy = true;
        }
      }
      bool failed;
      {
        std::lock_guard<std::mutex> lk(m);
        failed = st.failed;
      }
      if (failed) {
        std::lock_guard<std::mutex> lk(m);
        if (it.frame) ++st.frames_dropped, drop("frame", it.frame->index, it.frame->stamp_ns, "disk_error");
        else if (it.packet) ++st.packets_dropped;
        continue;
      }
      try {
        std::uint64_t bytes = 0;
        if (it.frame) {
          writer->addFrame(*it.frame);
          writer->flush();
          char name[40];
          std::snprintf(name, sizeof name, "%08llu.png", static_cast<unsigned long long>(it.frame->index));
          std::error_code ec;
          bytes = fs::file_size(fs::path(writer->stagingDir()) / "thermal" / name, ec) + 40;
        } else if (it.packet) {
          writer->addLidarPacket(it.packet->payload.data(), it.packet->payload.size(), it.packet->stamp_ns, it.packet->port);
          writer->flush();
          bytes = it.packet->payload.size() + 58;
        }
        const auto now = std::chrono::steady_clock::now();
        bool dirty;
        {
          std::lock_guard<std::mutex> lk(m);
          if (it.frame) ++st.frames_written;
          else if (it.packet) ++st.packets_written;
          st.bytes_written += bytes;
          st.write_cpu_s = threadCpuSeconds();
          dirty = lists_dirty;
        }
        if (dirty && now - last_lists > std::chrono::seconds(1)) {
          writeLists();
          last_lists = now;
        }
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lk(m);
        // A frame the writer refuses (e.g. a stamp going backwards after a reconnect) is dropped alone; a
        // write error (disk full, folder removed) stops the recording's writing.
        const std::string what = e.what();
        const bool disk = what.find("write failed") != std::string::npos || what.find("cannot") != std::string::npos;
        if (it.frame) ++st.frames_dropped, drop("frame", it.frame->index, it.frame->stamp_ns, disk ? "disk_error" : "refused");
        else ++st.packets_dropped;
        if (disk) {
          st.failed = true;
          st.error = what;
        } else if (st.error.empty()) {
          st.error = what;
        }
      }
    }
  }
};

SessionRecorder::SessionRecorder(const RecorderOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.opt = options;
  m.opt.info.lidar_port = kVelodyneDataPort;
  m.writer = std::make_unique<SessionWriter>(options.out_dir, m.opt.info, options.calibration);
  m.writer->addTextFile("recording.yaml", recordingYaml(m.opt));
  m.writer->flush();
  m.thread = std::thread([this] { impl_->run(); });
}

SessionRecorder::~SessionRecorder() {
  {
    std::lock_guard<std::mutex> lk(impl_->m);
    impl_->stop = true;
  }
  impl_->cv.notify_all();
  if (impl_->thread.joinable()) impl_->thread.join();
  if (!impl_->finished) {
    try {
      impl_->writeLists();
      impl_->writer->flush();
    } catch (...) {
    }
  }
}

void SessionRecorder::addFrame(const ThermalFramePtr& frame) {
  if (!frame) return;
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lk(m.m);
    ++m.st.frames_received;
    if (m.stop || m.st.failed || m.st.queued_frames >= m.opt.max_queued_frames) {
      ++m.st.frames_dropped;
      m.drop("frame", frame->index, frame->stamp_ns, m.st.failed ? "disk_error" : (m.stop ? "stopped" : "queue_full"));
      return;
    }
    ++m.st.queued_frames;
    m.q.push_back(Impl::Item{frame, nullptr});
  }
  m.cv.notify_one();
}

void SessionRecorder::addLidarPacket(const std::uint8_t* payload, std::size_t size, std::int64_t stamp_ns, int dst_port) {
  Impl& m = *impl_;
  int port = dst_port;
  if (dst_port == m.opt.source_data_port) port = kVelodyneDataPort;
  else if (dst_port == m.opt.source_position_port) port = kVelodynePositionPort;
  {
    std::lock_guard<std::mutex> lk(m.m);
    ++m.st.packets_received;
    if (m.stop || m.st.failed || m.st.queued_packets >= m.opt.max_queued_packets) {
      if (m.st.packets_dropped++ < 100000) m.drop("packet", m.st.packets_received - 1, stamp_ns, m.st.failed ? "disk_error" : "queue_full");
      return;
    }
    ++m.st.queued_packets;
    auto p = std::make_unique<Impl::Packet>();
    p->payload.assign(payload, payload + size);
    p->stamp_ns = stamp_ns;
    p->port = port;
    m.q.push_back(Impl::Item{nullptr, std::move(p)});
  }
  m.cv.notify_one();
}

void SessionRecorder::addEvent(std::int64_t stamp_ns, const std::string& event) {
  std::string e = event;
  for (char& c : e)
    if (c == '\n' || c == ',') c = ' ';
  std::lock_guard<std::mutex> lk(impl_->m);
  impl_->events.push_back(std::to_string(stamp_ns) + "," + e);
  impl_->lists_dirty = true;
}

void SessionRecorder::finish() {
  Impl& m = *impl_;
  if (m.finished) return;
  {
    std::lock_guard<std::mutex> lk(m.m);
    m.stop = true;
  }
  m.cv.notify_all();
  if (m.thread.joinable()) m.thread.join();
  m.writeLists();
  m.finished = true;
  m.writer->finish();
}

RecorderStats SessionRecorder::stats() const {
  std::lock_guard<std::mutex> lk(impl_->m);
  return impl_->st;
}

const std::string& SessionRecorder::partialDir() const { return impl_->writer->stagingDir(); }

}  // namespace thermomap
