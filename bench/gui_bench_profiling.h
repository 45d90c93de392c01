#pragma once
// THERMOMAP_BENCH_VERBOSE for the GUI stall benchmarks: a QApplication that prints every GUI-thread event
// over 20 ms (receiver class and name, event type) with the thread's own CPU time in it, on one clock with
// the benchmark's gap messages. The rest of a long event is the thread waiting for a core.
#include <QApplication>
#include <QElapsedTimer>
#include <cstdio>
#include <cstdlib>
#include <ctime>

namespace thermomap::bench {

inline bool guiBenchVerbose() {
  static const bool v = std::getenv("THERMOMAP_BENCH_VERBOSE") != nullptr;
  return v;
}

// Started by ProfilingApp; event and gap times in seconds on it.
inline QElapsedTimer& guiBenchClock() {
  static QElapsedTimer t;
  return t;
}
inline double guiBenchSeconds() { return double(guiBenchClock().nsecsElapsed()) * 1e-9; }

// CPU time of the calling thread (ms).
inline double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

class ProfilingApp : public QApplication {
 public:
  ProfilingApp(int& argc, char** argv) : QApplication(argc, argv) { guiBenchClock().start(); }
  bool notify(QObject* receiver, QEvent* e) override {
    if (!guiBenchVerbose()) return QApplication::notify(receiver, e);
    const int depth = depth_++;
    // Read before delivery: the event may delete its receiver (DeferredDelete).
    const char* cls = receiver->metaObject()->className();
    const QString name = receiver->objectName();
    const int type = int(e->type());
    QElapsedTimer t;
    t.start();
    const double cpu0 = threadCpuMs();
    const bool r = QApplication::notify(receiver, e);
    --depth_;
    const double ms = double(t.nsecsElapsed()) * 1e-6;
    if (depth == 0 && ms > 20)
      std::fprintf(stderr, "slow event %.1f ms (on CPU %.1f ms): %s (%s) type %d at %.3f s\n", ms, threadCpuMs() - cpu0,
                   cls, qPrintable(name), type, guiBenchSeconds());
    return r;
  }

 private:
  int depth_ = 0;
};

}  // namespace thermomap::bench
