#include "calib_worker.h"

#include <QMetaObject>
#include <chrono>
#include <exception>
#include <list>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <QThread>
#include <unistd.h>

namespace thermomap::gui {

struct CalibMailbox {
  std::mutex m;
  QObject* receiver = nullptr;
  void post(std::function<void()> fn) {
    std::lock_guard<std::mutex> lock(m);
    if (receiver) QMetaObject::invokeMethod(receiver, std::move(fn), Qt::QueuedConnection);
  }
};

namespace {

// Job threads (QThreads, so Qt objects made in a job, e.g. the report's QTextDocument, find their event
// dispatcher): reaped when finished, the rest waited for at exit (they only hold shared state).
struct ThreadRegistry {
  std::mutex m;
  std::list<QThread*> threads;
  void add(std::function<void()> fn) {
    std::lock_guard<std::mutex> lock(m);
    for (auto it = threads.begin(); it != threads.end();) {
      if ((*it)->isFinished()) {
        (*it)->wait();
        delete *it;
        it = threads.erase(it);
      } else {
        ++it;
      }
    }
    QThread* t = QThread::create(std::move(fn));
    t->setObjectName(QStringLiteral("calibration job"));
    threads.push_back(t);
    t->start();
  }
  ~ThreadRegistry() {
    std::lock_guard<std::mutex> lock(m);
    for (QThread* t : threads) {
      t->wait();
      delete t;
    }
  }
};

ThreadRegistry& registry() {
  static ThreadRegistry r;
  return r;
}

}  // namespace

std::int64_t calibNowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

CalibJob::CalibJob(QObject* receiver)
    : box_(std::make_shared<CalibMailbox>()), current_(std::make_shared<std::atomic<std::uint64_t>>(0)) {
  box_->receiver = receiver;
  registry();  // constructed before any job thread, destroyed (joined) after
}

CalibJob::~CalibJob() {
  cancel();
  std::lock_guard<std::mutex> lock(box_->m);
  box_->receiver = nullptr;
}

void CalibJob::cancel() {
  if (token_) token_->store(true);
  token_.reset();
  current_->store(++generation_);
  busy_ = false;
}

std::function<void(CalibJob::Continuation)> CalibJob::poster() const {
  auto box = box_;
  auto current = current_;
  const std::uint64_t gen = generation_ + 1;  // the job the next start() begins
  return [box, current, gen](Continuation fn) {
    if (current->load() != gen) return;
    box->post([current, gen, fn = std::move(fn)] {
      if (current->load() == gen) fn();
    });
  };
}

void CalibJob::start(Work work, std::function<void(const QString&)> on_error) {
  if (token_) token_->store(true);  // the running job (if any) is cancelled: its generation ends below
  token_ = std::make_shared<Token>(false);
  current_->store(++generation_);
  busy_ = true;
  const std::uint64_t gen = generation_;
  auto token = token_;
  auto box = box_;
  auto current = current_;
  // busy_ is cleared on the GUI thread by the final continuation (same generation only).
  auto finish = [this, gen, current](Continuation fn) {
    return [this, gen, current, fn = std::move(fn)] {
      if (current->load() != gen) return;
      busy_ = false;
      if (fn) fn();
    };
  };
  registry().add([work = std::move(work), on_error = std::move(on_error), token, box, current, gen, finish] {
    setpriority(PRIO_PROCESS, id_t(syscall(SYS_gettid)), 10);  // below the GUI thread
    Continuation result;
    try {
      result = work(*token);
    } catch (const std::exception& e) {
      const QString msg = QString::fromStdString(e.what());
      result = [on_error, msg] { on_error(msg); };
    }
    if (token->load() || current->load() != gen) return;  // cancelled or replaced: nothing is delivered
    box->post(finish(std::move(result)));
  });
}

}  // namespace thermomap::gui
