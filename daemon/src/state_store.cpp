#include "tcestd/daemon/state_store.hpp"

#include <ctime>

#include "tcestd/daemon/provenance.hpp"

namespace tcestd::daemon {
namespace {

// The wall clock, the time the state has learned up to (a vDSO call: no allocation).
std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

}  // namespace

std::string live_state_dir(const std::string& option, const char* env) {
  if (!option.empty()) return option;
  if (env == nullptr) return {};
  const std::string s(env);
  return s.substr(0, s.find(':'));
}

LearnedStateStore::LearnedStateStore(const std::string& dir, const config::Config& c)
    : enabled_(!dir.empty()),
      id_(learned_state_identity(c.vehicle_name, c.pipeline.friction.table)) {
  if (!enabled_) return;
  prov_ = learned_state_provenance(StateWriter::kRun, c);
  path_ = dir + "/" + kLearnedStateFileName;
  tmp_ = path_ + ".tmp";
  dir_ = dir;
  writer_ = std::thread([this] { writer_main(); });
}

LearnedStateStore::~LearnedStateStore() {
  if (!writer_.joinable()) return;
  {
    std::lock_guard<std::mutex> lk(m_);
    quit_ = true;
  }
  cv_.notify_one();
  writer_.join();
}

LearnedStateStatus LearnedStateStore::load(est::Pipeline& p, std::string& message) {
  if (!enabled_) {
    message =
        "no state directory (--state-dir or systemd's StateDirectory=): learned state "
        "is neither loaded nor saved";
    return LearnedStateStatus::kNone;
  }
  auto accept = [](const est::PipelineLearnedState& s, void* ctx) {
    return static_cast<est::Pipeline*>(ctx)->set_learned_state(s);
  };
  const LoadedLearnedState l = load_learned_state(path_, id_, accept, &p);
  message = l.message;
  sequence_ = l.sequence;
  if (l.status == LearnedStateStatus::kDefaulted) {
    // Neither read nor moved aside: saving over it would destroy what may still be good.
    enabled_ = false;
    message += "; learned state will not be saved over it";
  }
  // A state directory without a file yet: defaults in use.
  return l.status == LearnedStateStatus::kNone ? LearnedStateStatus::kDefaulted : l.status;
}

bool LearnedStateStore::request(const est::Pipeline& p) {
  if (!enabled_ || busy_.load(std::memory_order_acquire)) return false;
  // The slot is ours until busy_ is set: encode in place (a PipelineLearnedState on the
  // stack, the bytes into the slot), then hand it over.
  prov_.learned_until_unix_ns = realtime_ns();
  const std::size_t n = encode_learned_state(p.learned_state(), id_, sequence_ + 1, slot_.data(),
                                             slot_.size(), prov_);
  if (n == 0) return false;
  ++sequence_;
  slot_n_ = n;
  busy_.store(true, std::memory_order_release);
  {
    // Held only while the writer is between two waits, never during its I/O.
    std::lock_guard<std::mutex> lk(m_);
    pending_ = true;
  }
  cv_.notify_one();
  return true;
}

bool LearnedStateStore::write_slot(std::size_t n) {
  SaveError e;
  const bool ok =
      write_learned_state_file(path_.c_str(), tmp_.c_str(), dir_.c_str(), slot_.data(), n, e);
  if (ok) {
    saves_.fetch_add(1, std::memory_order_relaxed);
  } else {
    err_step_.store(e.step, std::memory_order_relaxed);
    err_no_.store(e.err, std::memory_order_relaxed);
    failures_.fetch_add(1, std::memory_order_relaxed);
  }
  last_failed_.store(!ok, std::memory_order_release);
  return ok;
}

void LearnedStateStore::writer_main() {
  for (;;) {
    {
      std::unique_lock<std::mutex> lk(m_);
      cv_.wait(lk, [this] { return pending_ || quit_; });
      if (!pending_) return;  // quit with nothing left to write
      pending_ = false;
    }
    write_slot(slot_n_);
    busy_.store(false, std::memory_order_release);
  }
}

LearnedStateStore::Report LearnedStateStore::report() const {
  Report r;
  r.saves = saves_.load(std::memory_order_relaxed);
  r.failures = failures_.load(std::memory_order_relaxed);
  r.last_failed = last_failed_.load(std::memory_order_acquire);
  r.last_error =
      SaveError{err_step_.load(std::memory_order_relaxed), err_no_.load(std::memory_order_relaxed)};
  return r;
}

bool LearnedStateStore::save_now(const est::Pipeline& p, std::string& message) {
  if (!enabled_) {
    message = "not saved (no state directory, or an unreadable file is kept)";
    return true;
  }
  // The writer finishes what it has (a newer state follows), then stops.
  if (writer_.joinable()) {
    {
      std::lock_guard<std::mutex> lk(m_);
      quit_ = true;
    }
    cv_.notify_one();
    writer_.join();
  }
  prov_.learned_until_unix_ns = realtime_ns();
  const std::size_t n = encode_learned_state(p.learned_state(), id_, sequence_ + 1, slot_.data(),
                                             slot_.size(), prov_);
  if (n == 0) {
    message = path_ + ": state does not fit its layout";
    return false;
  }
  ++sequence_;
  if (!write_slot(n)) {
    const Report r = report();
    message = save_error_message(r.last_error, path_, tmp_, dir_) + "; the previous file is kept";
    return false;
  }
  message = path_ + ": saved (sequence " + std::to_string(sequence_) + ", " +
            std::to_string(saves_.load()) + " saves, " + std::to_string(failures_.load()) +
            " failed)";
  return true;
}

}  // namespace tcestd::daemon
