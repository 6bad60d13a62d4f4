// `tcestd status`: asks a running `tcestd run` on its status socket and prints the reply
// (docs/live.md, "Status").
#include <dirent.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "cli.hpp"
#include "tcestd/daemon/status_server.hpp"

namespace cli {
namespace {

constexpr int kTimeoutMs = 5000;  ///< for the whole exchange

// The instances that have a status socket under /run/tcestd.
std::vector<std::string> running_instances() {
  std::vector<std::string> v;
  DIR* d = ::opendir("/run/tcestd");
  if (!d) return v;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name == "." || name == "..") continue;
    if (::access(tcestd::daemon::status_socket_of_instance(name).c_str(), F_OK) == 0)
      v.push_back(name);
  }
  ::closedir(d);
  return v;
}

int fail(const std::string& path, const std::string& why) {
  std::fprintf(stderr, "tcestd: status %s: %s\n", path.c_str(), why.c_str());
  return kExitFailure;
}

std::int64_t now_ms() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t(ts.tv_sec) * 1000 + ts.tv_nsec / 1'000'000;
}

// Waits for `events` on `fd` until `deadline` (CLOCK_MONOTONIC ms); false on a timeout.
bool wait_for(int fd, short events, std::int64_t deadline) {
  for (;;) {
    const std::int64_t left = deadline - now_ms();
    if (left <= 0) return false;
    pollfd p{fd, events, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left));
    if (r > 0) return true;
    if (r < 0 && errno != EINTR) return false;
  }
}

// One request on `path`; the reply into `reply`. "" on success, else why not.
std::string ask(const std::string& path, const char* request, std::string& reply) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (path.size() >= sizeof a.sun_path) return "the path is too long for a Unix socket";
  std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return std::string("socket: ") + std::strerror(errno);
  std::string why;
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const int err = errno;
    why = std::strerror(err);
    if (err == ENOENT || err == ECONNREFUSED) why += " (is tcestd run running with this socket?)";
    if (err == EACCES)
      why += " (the socket's group may ask: docs/live.md, \"Status\", says how to join it)";
  } else {
    const std::int64_t deadline = now_ms() + kTimeoutMs;
    const std::size_t n = std::strlen(request);
    if (::send(fd, request, n, MSG_NOSIGNAL) != static_cast<ssize_t>(n)) {
      why = std::string("send: ") + std::strerror(errno);
    } else {
      char buf[4096];
      for (;;) {
        if (!wait_for(fd, POLLIN, deadline)) {
          why = "no reply within 5 s";
          break;
        }
        const ssize_t k = ::recv(fd, buf, sizeof buf, 0);
        if (k < 0 && errno == EINTR) continue;
        if (k < 0) {
          why = std::string("recv: ") + std::strerror(errno);
          break;
        }
        if (k == 0) break;
        reply.append(buf, static_cast<std::size_t>(k));
      }
    }
  }
  ::close(fd);
  return why;
}

}  // namespace

int cmd_status(const std::vector<std::string>& args) {
  bool json = false;
  std::string path, instance;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--json")
      json = true;
    else if (args[i] == "--socket" && take_value(args, i, path))
      continue;
    else if (!args[i].empty() && args[i][0] != '-' && instance.empty())
      instance = args[i];
    else
      return usage_error("unknown option for status: " + args[i]);
  }
  if (!path.empty() && !instance.empty())
    return usage_error("status takes --socket PATH or an INSTANCE, not both");
  if (instance.find('/') != std::string::npos)
    return usage_error("status: an INSTANCE is a name (tcestd@NAME), not a path: " + instance);
  if (path.empty() && instance.empty()) {
    const std::vector<std::string> found = running_instances();
    if (found.empty())
      return fail("/run/tcestd", "no instance has a status socket (is tcestd@NAME running?)");
    if (found.size() > 1) {
      std::string names;
      for (const std::string& n : found) names += " " + n;
      return usage_error("status: several instances run, name one:" + names);
    }
    instance = found.front();
  }
  if (path.empty()) path = tcestd::daemon::status_socket_of_instance(instance);
  std::string reply;
  const std::string why = ask(path, json ? "json\n" : "status\n", reply);
  if (!why.empty()) return fail(path, why);
  if (reply.rfind("error: ", 0) == 0) return fail(path, reply.substr(7, reply.find('\n') - 7));
  std::fputs(reply.c_str(), stdout);
  return kExitOk;
}

}  // namespace cli
