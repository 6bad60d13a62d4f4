// The asking side of the status socket on the host: the instances under a runtime root, a
// reply that is empty or cut off, a server that never answers or never accepts, and a runtime
// folder the user may not look into.
#include <catch2/catch.hpp>

#include <grp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "tcestd/daemon/status_client.hpp"
#include "tcestd/daemon/status_server.hpp"

using namespace tcestd::daemon;

namespace {

std::string temp_dir() {
  char dir[] = "/tmp/tcestd-status-client-XXXXXX";
  REQUIRE(::mkdtemp(dir) != nullptr);
  REQUIRE(::chmod(dir, 0755) == 0);  // an unprivileged user may look in, as into /run/tcestd
  return dir;
}

// A socket bound at `path`; listening when `backlog` >= 0. Its descriptor.
int bound_socket(const std::string& path, int backlog = -1) {
  sockaddr_un a{};
  REQUIRE(status_socket_address(path, a));
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  REQUIRE(fd >= 0);
  REQUIRE(::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0);
  if (backlog >= 0) REQUIRE(::listen(fd, backlog) == 0);
  return fd;
}

// A server that takes one connection, reads its request and answers `reply` (or nothing at
// all when `answer` is false: it then holds the connection until `listener` is shut down).
struct OneShot {
  std::string path;
  int listener;
  std::thread t;
  OneShot(const std::string& where, std::string reply, bool answer = true)
      : path(where), listener(bound_socket(where, 1)) {
    t = std::thread([this, reply, answer] {
      const int c = ::accept(listener, nullptr, nullptr);
      if (c < 0) return;
      char buf[64];
      (void)::recv(c, buf, sizeof buf, 0);
      if (answer) {
        if (!reply.empty()) (void)::send(c, reply.data(), reply.size(), MSG_NOSIGNAL);
      } else {
        pollfd p{listener, POLLIN, 0};
        ::poll(&p, 1, 5000);
      }
      ::close(c);
    });
  }
  ~OneShot() {
    ::shutdown(listener, SHUT_RDWR);
    t.join();
    ::close(listener);
  }
};

// `fn` run as the unprivileged user 65534 (in a child process when this one is root, since
// root may look into any folder); what it returns.
template <class Fn>
std::string as_unprivileged(Fn fn) {
  if (::geteuid() != 0) return fn();
  int p[2];
  REQUIRE(::pipe(p) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::close(p[0]);
    if (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(2);
    const std::string r = fn();
    const ssize_t w = ::write(p[1], r.data(), r.size());
    ::_exit(w == static_cast<ssize_t>(r.size()) ? 0 : 3);
  }
  ::close(p[1]);
  std::string out;
  char buf[512];
  for (ssize_t k; (k = ::read(p[0], buf, sizeof buf)) > 0;)
    out.append(buf, static_cast<std::size_t>(k));
  ::close(p[0]);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}

}  // namespace

TEST_CASE("a whole reply is taken, an empty or a cut-off one is a failure") {
  const std::string dir = temp_dir();
  std::string reply;
  {
    OneShot srv(dir + "/whole.sock", "Version : x\nTicks : 1\n");
    CHECK(ask_status(srv.path, "status\n", 3000, reply).empty());
    CHECK(reply == "Version : x\nTicks : 1\n");
  }
  {
    OneShot srv(dir + "/empty.sock", "");
    CHECK(ask_status(srv.path, "status\n", 3000, reply) ==
          "the daemon closed the connection without a reply");
  }
  {
    OneShot srv(dir + "/cut.sock", "Version : x\nTick");
    CHECK(ask_status(srv.path, "status\n", 3000, reply) == "the reply is cut off after 16 bytes");
  }
}

TEST_CASE("a server that never answers, or never accepts, costs the deadline") {
  const std::string dir = temp_dir();
  std::string reply;
  {
    OneShot srv(dir + "/mute.sock", "", false);
    CHECK(ask_status(srv.path, "status\n", 200, reply) == "no reply within 0.2 s");
  }
  // Every slot of a status server taken and its listen queue full: the connection itself
  // waits, and the deadline covers it.
  StatusBoard board;
  StatusServer server(board, {10000, 10000});
  const std::string path = dir + "/full.sock";
  REQUIRE(server.start(path).empty());
  sockaddr_un a{};
  REQUIRE(status_socket_address(path, a));
  std::vector<int> held;
  for (int k = 0; k < 64; ++k) {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    REQUIRE(fd >= 0);
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      REQUIRE(errno == EAGAIN);
      ::close(fd);
      break;
    }
    held.push_back(fd);
  }
  REQUIRE(held.size() > StatusServer::kClients);
  REQUIRE(held.size() < 64);
  CHECK(ask_status(path, "status\n", 300, reply) == "no reply within 0.3 s");
  for (int fd : held) ::close(fd);
}

TEST_CASE("the instances: subfolders with a socket, or that the user may not look into") {
  const std::string root = temp_dir();
  for (const char* d : {"can1", "can0", "gone", "locked"})
    REQUIRE(::mkdir((root + "/" + d).c_str(), 0755) == 0);
  std::vector<int> fds;
  for (const char* d : {"can0", "can1", "locked"})
    fds.push_back(bound_socket(root + "/" + d + "/" + kStatusSocketName, 1));
  std::FILE* f = std::fopen((root + "/plain").c_str(), "w");
  REQUIRE(f != nullptr);
  std::fclose(f);
  CHECK(joined(status_instances(root)) == "can0,can1,locked");
  CHECK(status_instances(root + "/nosuch").empty());
  // A runtime folder of a group the user is not in (0750 under the unit; here 0700 of
  // another user, or of this one with no permission at all).
  REQUIRE(::chmod((root + "/locked").c_str(), ::geteuid() == 0 ? 0700 : 0) == 0);
  CHECK(as_unprivileged([&] { return joined(status_instances(root)); }) == "can0,can1,locked");
  const std::string why = as_unprivileged([&] {
    std::string reply;
    return ask_status(root + "/locked/" + kStatusSocketName, "status\n", 1000, reply);
  });
  CHECK(why.find(std::strerror(EACCES)) == 0);
  CHECK(why.find("docs/live.md, \"Status\"") != std::string::npos);
  REQUIRE(::chmod((root + "/locked").c_str(), 0755) == 0);
  for (int fd : fds) ::close(fd);
}
