// `tcestd run`: the ordered start and stop of the live loop (live/live_loop.hpp), and its
// restart on a reload.
#include "tcestd/daemon/live.hpp"

#include <signal.h>
#include <sys/signalfd.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "live/live_loop.hpp"
#include "live/loop_log.hpp"
#include "log/log_queue.hpp"
#include "tcestd/daemon/state_store.hpp"
#include "tcestd/daemon/status_server.hpp"

namespace tcestd::daemon {

using live::kErr;
using live::kInfo;
using live::kWarn;
using live::Live;
using live::log_line;

int run_live(config::Config c, const LiveOptions& opt) {
  // The run's lines, the loop's and the rest, go through one queue in their order (the
  // queue's thread writes them); destroyed last, it writes what is left.
  log::LoopQueue log_queue;
  // Refused before anything opens, with the usage errors' exit code 2: a folder others may
  // write lets them plant links at the learned state's names (check_state_dir()).
  // The folder's lock, held until the daemon exits: one writer of the file at a time, and
  // `tcestd state reset` refuses while it is held.
  StateDirLock state_lock;
  if (!opt.state_dir.empty()) {
    std::string bad = check_state_dir(opt.state_dir);
    if (bad.empty()) bad = state_lock.acquire(opt.state_dir);
    if (bad == kStateDirLockHeld)
      bad = opt.state_dir +
            ": locked by another process (a tcestd run on the same folder, or "
            "a tcestd state reset or import writing it)";
    if (!bad.empty()) {
      log_line(kErr, "state directory %s", bad.c_str());
      return 2;
    }
  }
  // Signals arrive through a signalfd read by the loop: no handler runs asynchronously, the
  // loop sees them between two frames. Blocked before anything else so none is lost.
  sigset_t mask;
  sigemptyset(&mask);
  sigaddset(&mask, SIGTERM);
  sigaddset(&mask, SIGINT);
  sigaddset(&mask, SIGHUP);
  if (::sigprocmask(SIG_BLOCK, &mask, nullptr) != 0) {
    log_line(kErr, "sigprocmask: %s", std::strerror(errno));
    return 1;
  }
  const int sigfd = ::signalfd(-1, &mask, SFD_NONBLOCK | SFD_CLOEXEC);
  if (sigfd < 0) {
    log_line(kErr, "signalfd: %s", std::strerror(errno));
    return 1;
  }
  if (opt.state_dir.empty())
    log_line(kWarn,
             "no state directory (--state-dir, or StateDirectory= in the unit): learned "
             "state is not kept across restarts");
  if (opt.listen_only) c.outputs.listen_only = true;
  // The status socket (docs/live.md, "Status"): its thread is started with the signals
  // blocked, so that they reach the loop's signalfd only. It lives across reloads; a socket
  // that cannot be opened is logged and the daemon runs on without it.
  const std::int64_t started_ns = live::clock_ns(CLOCK_MONOTONIC);
  auto board = std::make_unique<StatusBoard>();
  std::unique_ptr<StatusServer> status;
  if (!opt.status_socket.empty()) {
    status = std::make_unique<StatusServer>(*board);
    const std::string bad = status->start(opt.status_socket);
    if (bad.empty()) {
      log_line(kInfo, "status: answering on %s", opt.status_socket.c_str());
    } else {
      log_line(kWarn, "status socket %s: %s; running without it", opt.status_socket.c_str(),
               bad.c_str());
      status.reset();
    }
  }
  std::uint32_t reloads = 0;
  int rc = 0;
  for (;;) {
    // The journal's fields and the level of this configuration (a reload may change them).
    std::vector<std::string> interfaces = c.interfaces;
    if (!c.outputs.listen_only) interfaces.push_back(c.outputs.interface);
    log::set_context(c.path, interfaces);
    log::set_level_from(c.logging);
    if (c.outputs.listen_only)
      log_line(kInfo, "listen-only: estimating without transmitting (no socket sends on %s)",
               c.outputs.interface.c_str());
    // Ordered start: learned state, then the sockets and the loop; reverse on the way out.
    // The store (and its writer thread) lives as long as one configuration: a reload may
    // change the vehicle or the table's axis, hence the file's identity.
    auto store = std::make_unique<LearnedStateStore>(opt.state_dir, c);
    auto live = std::make_unique<Live>(c, opt, *store);
    if (status) live->report_status(board.get(), started_ns, reloads);
    live->load_state();
    std::string why;
    if (!live->start(sigfd, why)) {
      log_line(kErr, "start-up failed: %s", why.c_str());
      rc = 1;
      break;
    }
    config::Config next;
    const Live::Outcome out = live->run(next);
    ::sd_notify(0, out == Live::Outcome::kStop ? "STOPPING=1" : "RELOADING=1");
    log_line(kInfo, out == Live::Outcome::kStop ? "stopping" : "reloading: restarting the loop");
    live->close_all();
    // Synchronous: the writer thread finishes its file, then the final state is written.
    live->save_state();
    live->summary();
    live.reset();
    store.reset();
    if (out == Live::Outcome::kStop) break;
    c = std::move(next);
    ++reloads;
  }
  ::close(sigfd);
  return rc;
}

}  // namespace tcestd::daemon
