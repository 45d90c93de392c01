#pragma once
// Runs the engine over a recorded session on a worker thread: SensorSource -> Pipeline (tracking) ->
// mapping sink on its own thread (AsyncKeyframeSink) -> MapBuilder. Everything the GUI sees goes through
// the EngineBridge as immutable snapshots. Cancel stops reading at once; what was tracked and mapped so far
// is kept and reported in the outcome.
#include <QObject>
#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "thermomap/gui/engine_bridge.h"

namespace thermomap {
class SensorSource;
}

namespace thermomap::gui {

struct RunOptions {
  std::vector<std::pair<std::string, std::string>> parameters;  // registry overrides (name, text)
  double speed = 0;            // x real time; 0 = as fast as the engine can
  double map_interval_s = 1.0; // wall time between map rebuilds shown live
  bool build_final_map = true;
  bool loop_closure = true;    // unless the parameters turn engine.loop_closure off
  int worker_nice = 15;        // the engine's threads run this much below the GUI (0: same priority)
  // A bare .pcap as the session path: its folder of 16-bit frames and rig calibration YAML (both needed).
  std::string frames_dir, calibration;
  // Set: run this source instead of opening the session path (live sensors, LiveController::runSource()).
  std::shared_ptr<SensorSource> source;
};

class RunController : public QObject {
  Q_OBJECT
 public:
  explicit RunController(QObject* parent = nullptr);  // owns its EngineBridge
  ~RunController() override;  // cancels and joins (the final map build is skipped)

  // false (and nothing starts) while a run is active.
  bool start(const std::string& session_path, const RunOptions& options);
  bool isRunning() const { return running_; }
  void setSpeed(double speed) { speed_ = speed; }
  EngineBridge* bridge() const { return bridge_; }
  const RunOutcomePtr& lastOutcome() const { return outcome_; }

 public slots:
  void cancel();

 signals:
  void started();
  void runFinished(thermomap::gui::RunOutcomePtr outcome);

 private:
  void work(std::string path, RunOptions options);
  void join();

  EngineBridge* bridge_;
  std::thread thread_;
  std::atomic<bool> cancel_{false}, abandon_{false};
  std::atomic<double> speed_{0};
  bool running_ = false;
  RunOutcomePtr outcome_;
};

}  // namespace thermomap::gui
