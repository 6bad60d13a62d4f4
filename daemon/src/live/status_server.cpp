// The status socket's thread: one poll(2) over the listening socket, an eventfd that stops it
// and up to kClients connections, each with its deadline.
#include "tcestd/daemon/status_server.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "clock.hpp"
#include "tcestd/daemon/state_store.hpp"

namespace tcestd::daemon {
namespace {

constexpr std::int64_t kMsNs = 1'000'000;
constexpr std::size_t kStack = 256 * 1024;  ///< the thread's stack: the replies live in the heap

std::int64_t monotonic_ns() {
  return live::clock_ns(CLOCK_MONOTONIC);
}

// A socket at `path` that no process answers on (what a killed daemon leaves) is removed; one
// that answers, or a name that is not a socket, is left alone.
std::string clear_stale(const std::string& path, const sockaddr_un& a) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return errno == ENOENT ? "" : std::strerror(errno);
  if (!S_ISSOCK(st.st_mode)) return "exists and is not a socket";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return std::string("socket: ") + std::strerror(errno);
  const int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  const int err = errno;
  ::close(fd);
  if (rc == 0) return "another process answers on it (a tcestd run on the same instance?)";
  if (err != ECONNREFUSED) return std::string("connect: ") + std::strerror(err);
  if (::unlink(path.c_str()) != 0) return std::string("unlink: ") + std::strerror(errno);
  return {};
}

}  // namespace

std::string status_socket_path(const std::string& option, const char* runtime_directory_env) {
  if (!option.empty()) return option;
  const std::string dir = live_state_dir("", runtime_directory_env);
  return dir.empty() ? std::string() : dir + "/" + kStatusSocketName;
}

std::string status_socket_of_instance(const std::string& name) {
  return std::string(kStatusRuntimeRoot) + "/" + name + "/" + kStatusSocketName;
}

bool status_socket_address(const std::string& path, sockaddr_un& a) {
  a = {};
  a.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof a.sun_path) return false;
  std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
  return true;
}

StatusServer::StatusServer(StatusBoard& board, Limits limits) : board_(board), limits_(limits) {
  for (Client& c : clients_) c.reply = std::make_unique<char[]>(kStatusReplyMax);
}

StatusServer::~StatusServer() {
  if (running_) {
    stop_.store(true);
    // EINTR and EAGAIN (a full counter) are tried again, a few times; a write that still fails
    // leaves the stop to the flag, which the thread reads within kStopPollMs.
    const std::uint64_t one = 1;
    for (int tries = 0; tries < 100; ++tries) {
      const ssize_t w = ::write(wake_, &one, sizeof one);
      if (w == static_cast<ssize_t>(sizeof one) || (w < 0 && errno != EINTR && errno != EAGAIN))
        break;
    }
    ::pthread_join(thread_, nullptr);
  }
  for (Client& c : clients_) drop(c);
  if (listen_ >= 0) {
    ::close(listen_);
    ::unlink(path_.c_str());
  }
  if (wake_ >= 0) ::close(wake_);
}

std::string StatusServer::start(const std::string& path) {
  sockaddr_un a{};
  if (!status_socket_address(path, a))
    return "the path is empty or longer than " + std::to_string(sizeof a.sun_path - 1) + " bytes";
  if (std::string bad = clear_stale(path, a); !bad.empty()) return bad;
  listen_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_ < 0) return std::string("socket: ") + std::strerror(errno);
  // Created owner-only, then opened to the group: never, even for a moment, to others.
  const mode_t old = ::umask(0177);
  const int rc = ::bind(listen_, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  const int err = errno;
  ::umask(old);
  if (rc != 0) {
    ::close(listen_);
    listen_ = -1;
    return std::string("bind: ") + std::strerror(err);
  }
  path_ = path;
  if (::chmod(path.c_str(), 0660) != 0) return std::string("chmod: ") + std::strerror(errno);
  if (::listen(listen_, 8) != 0) return std::string("listen: ") + std::strerror(errno);
  wake_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (wake_ < 0) return std::string("eventfd: ") + std::strerror(errno);
  pthread_attr_t attr;
  ::pthread_attr_init(&attr);
  ::pthread_attr_setstacksize(&attr, kStack);
  const int e = ::pthread_create(&thread_, &attr, &StatusServer::thread_main, this);
  ::pthread_attr_destroy(&attr);
  if (e != 0) return std::string("pthread_create: ") + std::strerror(e);
  running_ = true;
  return {};
}

void* StatusServer::thread_main(void* self) {
  static_cast<StatusServer*>(self)->serve();
  return nullptr;
}

void StatusServer::serve() {
  std::array<pollfd, 2 + kClients> fds{};
  std::array<Client*, 2 + kClients> owner{};
  while (!stop_.load()) {
    const std::int64_t now = monotonic_ns();
    std::int64_t next = -1;
    for (Client& c : clients_) {
      if (c.fd < 0) continue;
      if (now >= c.deadline_ns) {
        ++timed_out_;
        drop(c);
        continue;
      }
      next = next < 0 ? c.deadline_ns : std::min(next, c.deadline_ns);
    }
    nfds_t n = 0;
    fds[n++] = {wake_, POLLIN, 0};
    const bool room =
        std::any_of(clients_.begin(), clients_.end(), [](const Client& c) { return c.fd < 0; });
    // While every slot is taken, further connections wait in the listen queue.
    if (room) fds[n++] = {listen_, POLLIN, 0};
    for (Client& c : clients_) {
      if (c.fd < 0) continue;
      owner[n] = &c;
      fds[n++] = {c.fd, static_cast<short>(c.replying ? POLLOUT : POLLIN), 0};
    }
    const int timeout = next < 0 ? kStopPollMs
                                 : static_cast<int>(std::clamp<std::int64_t>(
                                       (next - now + kMsNs - 1) / kMsNs, 1, kStopPollMs));
    const int r = ::poll(fds.data(), n, timeout);
    if (r < 0 && errno != EINTR) return;
    if (r <= 0) continue;
    if (fds[0].revents) return;
    const std::int64_t t = monotonic_ns();
    for (nfds_t i = 1; i < n; ++i) {
      if (!fds[i].revents) continue;
      if (fds[i].fd == listen_) {
        accept_one(t);
      } else if (owner[i]->replying) {
        send_some(*owner[i]);
      } else {
        on_readable(*owner[i], t);
      }
    }
  }
}

void StatusServer::accept_one(std::int64_t now) {
  const int fd = ::accept4(listen_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (fd < 0) return;
  for (Client& c : clients_) {
    if (c.fd >= 0) continue;
    c.fd = fd;
    c.deadline_ns = now + std::int64_t(limits_.request_ms) * kMsNs;
    c.request_n = 0;
    c.replying = false;
    c.sent = c.reply_n = 0;
    return;
  }
  ::close(fd);
}

void StatusServer::on_readable(Client& c, std::int64_t now) {
  const ssize_t k =
      ::recv(c.fd, c.request.data() + c.request_n, c.request.size() - c.request_n, MSG_DONTWAIT);
  if (k < 0) {
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) drop(c);
    return;
  }
  c.request_n += static_cast<std::size_t>(k);
  const bool eof = k == 0;
  const void* nl = std::memchr(c.request.data(), '\n', c.request_n);
  if (nl || eof || c.request_n == c.request.size()) answer(c, now);
}

void StatusServer::answer(Client& c, std::int64_t now) {
  const char* begin = c.request.data();
  const char* nl = static_cast<const char*>(std::memchr(begin, '\n', c.request_n));
  std::size_t len = nl ? static_cast<std::size_t>(nl - begin) : c.request_n;
  if (len && begin[len - 1] == '\r') --len;
  const auto is = [&](const char* word) {
    return std::strlen(word) == len && std::memcmp(begin, word, len) == 0;
  };
  char* out = c.reply.get();
  const bool text = is("status") || is("");
  if (!nl && c.request_n == c.request.size()) {
    ++refused_;
    c.reply_n = static_cast<std::size_t>(std::snprintf(
        out, kStatusReplyMax, "error: request longer than %zu bytes\n", kRequestMax - 1));
  } else if (!text && !is("json")) {
    ++refused_;
    c.reply_n = static_cast<std::size_t>(
        std::snprintf(out, kStatusReplyMax, "error: unknown request (send 'status' or 'json')\n"));
  } else if (!board_.read(snap_)) {
    c.reply_n = static_cast<std::size_t>(
        std::snprintf(out, kStatusReplyMax, "error: the loop has not started yet\n"));
  } else {
    const std::int64_t t = monotonic_ns();
    c.reply_n = text ? format_status_text(snap_, t, out, kStatusReplyMax)
                     : format_status_json(snap_, t, out, kStatusReplyMax);
  }
  c.replying = true;
  c.sent = 0;
  c.deadline_ns = now + std::int64_t(limits_.reply_ms) * kMsNs;
  send_some(c);
}

void StatusServer::send_some(Client& c) {
  while (c.sent < c.reply_n) {
    const ssize_t k =
        ::send(c.fd, c.reply.get() + c.sent, c.reply_n - c.sent, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (k < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return;  // POLLOUT later
      drop(c);
      return;
    }
    c.sent += static_cast<std::size_t>(k);
  }
  ++served_;
  drop(c);
}

void StatusServer::drop(Client& c) {
  if (c.fd >= 0) ::close(c.fd);
  c.fd = -1;
  c.replying = false;
}

}  // namespace tcestd::daemon
