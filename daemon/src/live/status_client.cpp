// `tcestd status`'s side of the socket: the instances under the runtime root, and one request
// on a non-blocking socket, every wait bounded by the same deadline.
#include "tcestd/daemon/status_client.hpp"

#include <dirent.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "clock.hpp"
#include "tcestd/daemon/status_server.hpp"

namespace tcestd::daemon {
namespace {

constexpr int kRetryMs = 10;  ///< between two connects while the listen queue is full

std::int64_t now_ms() {
  return live::clock_ns(CLOCK_MONOTONIC) / live::kMs;
}

// Waits for `events` on `fd` (none: only the time) for at most `cap_ms` and not past
// `deadline`; false once the deadline has passed or poll fails.
bool wait_for(int fd, short events, std::int64_t deadline, std::int64_t cap_ms = -1) {
  for (;;) {
    std::int64_t left = deadline - now_ms();
    if (left <= 0) return false;
    if (cap_ms >= 0) left = std::min(left, cap_ms);
    pollfd p{fd, events, 0};
    const int r = ::poll(&p, events ? 1 : 0, static_cast<int>(left));
    if (r > 0 || (r == 0 && cap_ms >= 0)) return true;
    if (r < 0 && errno != EINTR) return false;
  }
}

std::string timed_out(int timeout_ms) {
  char b[48];
  std::snprintf(b, sizeof b, "no reply within %g s", timeout_ms / 1000.0);
  return b;
}

std::string connect_error(int err) {
  std::string why = std::strerror(err);
  if (err == ENOENT || err == ECONNREFUSED) why += " (is tcestd run running with this socket?)";
  if (err == EACCES)
    why += " (the socket's group may ask: docs/live.md, \"Status\", says how to join it)";
  return why;
}

// Connects the non-blocking `fd` to `a` by `deadline`. A full listen queue (EAGAIN: every
// slot of the server is busy) is tried again until the deadline.
std::string connect_by(int fd, const sockaddr_un& a, std::int64_t deadline, int timeout_ms) {
  for (;;) {
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0) return {};
    const int err = errno;
    if (err == EINTR) continue;
    if (err == EAGAIN) {
      if (!wait_for(-1, 0, deadline, kRetryMs)) return timed_out(timeout_ms);
      continue;
    }
    if (err != EINPROGRESS) return connect_error(err);
    if (!wait_for(fd, POLLOUT, deadline)) return timed_out(timeout_ms);
    int so = 0;
    socklen_t len = sizeof so;
    if (::getsockopt(fd, SOL_SOCKET, SO_ERROR, &so, &len) != 0) so = errno;
    return so ? connect_error(so) : std::string();
  }
}

std::string exchange(int fd, const std::string& request, std::int64_t deadline, int timeout_ms,
                     std::string& reply) {
  for (std::size_t sent = 0; sent < request.size();) {
    if (!wait_for(fd, POLLOUT, deadline)) return timed_out(timeout_ms);
    const ssize_t k = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (k < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (k < 0) return std::string("send: ") + std::strerror(errno);
    sent += static_cast<std::size_t>(k);
  }
  char buf[4096];
  for (;;) {
    if (!wait_for(fd, POLLIN, deadline)) return timed_out(timeout_ms);
    const ssize_t k = ::recv(fd, buf, sizeof buf, 0);
    if (k < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (k < 0) return std::string("recv: ") + std::strerror(errno);
    if (k == 0) return {};
    reply.append(buf, static_cast<std::size_t>(k));
  }
}

}  // namespace

std::vector<std::string> status_instances(const std::string& root) {
  std::vector<std::string> v;
  DIR* d = ::opendir(root.c_str());
  if (!d) return v;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name == "." || name == "..") continue;
    struct stat st {};
    if (::fstatat(::dirfd(d), e->d_name, &st, 0) != 0 || !S_ISDIR(st.st_mode)) continue;
    const std::string sock = root + "/" + name + "/" + kStatusSocketName;
    if (::lstat(sock.c_str(), &st) == 0 || errno == EACCES) v.push_back(name);
  }
  ::closedir(d);
  std::sort(v.begin(), v.end());
  return v;
}

std::string ask_status(const std::string& path, const std::string& request, int timeout_ms,
                       std::string& reply) {
  reply.clear();
  sockaddr_un a{};
  if (!status_socket_address(path, a)) return "the path is empty or too long for a Unix socket";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return std::string("socket: ") + std::strerror(errno);
  const std::int64_t deadline = now_ms() + timeout_ms;
  std::string why = connect_by(fd, a, deadline, timeout_ms);
  if (why.empty()) why = exchange(fd, request, deadline, timeout_ms, reply);
  ::close(fd);
  if (!why.empty()) return why;
  if (reply.empty()) return "the daemon closed the connection without a reply";
  if (reply.back() != '\n')
    return "the reply is cut off after " + std::to_string(reply.size()) + " bytes";
  return {};
}

}  // namespace tcestd::daemon
