// The status socket on the host (a Unix socket; no CAN needed): replies, bad requests, and
// clients that stall, while a publisher standing in for the loop keeps publishing.
#include <catch2/catch.hpp>

#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include "tcestd/daemon/status_server.hpp"

using namespace tcestd::daemon;
using namespace std::chrono_literals;

namespace {

std::string temp_socket(const char* name) {
  char dir[] = "/tmp/tcestd-status-XXXXXX";
  REQUIRE(::mkdtemp(dir) != nullptr);
  return std::string(dir) + "/" + name;
}

int connect_to(const std::string& path) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  REQUIRE(fd >= 0);
  REQUIRE(::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0);
  return fd;
}

// Reads until the server closes; "" if it has not within `ms`.
std::string read_all(int fd, int ms = 3000) {
  std::string out;
  char buf[4096];
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, ms) <= 0) return "(no reply)";
    const ssize_t k = ::recv(fd, buf, sizeof buf, 0);
    if (k <= 0) return out;
    out.append(buf, static_cast<std::size_t>(k));
  }
}

std::string ask(const std::string& path, const std::string& request) {
  const int fd = connect_to(path);
  REQUIRE(::send(fd, request.data(), request.size(), MSG_NOSIGNAL) ==
          static_cast<ssize_t>(request.size()));
  std::string r = read_all(fd);
  ::close(fd);
  return r;
}

// Whether `done` holds within a deadline of seconds (checked every millisecond).
template <class Done>
bool eventually(Done done) {
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

// Stands in for the loop: publishes as fast as it can and counts its publications.
struct Publisher {
  StatusBoard& board;
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> count{0};
  std::thread t;
  explicit Publisher(StatusBoard& b) : board(b) {
    t = std::thread([this] {
      StatusSnapshot s;
      std::snprintf(s.version, sizeof s.version, "test");
      std::snprintf(s.config_path, sizeof s.config_path, "c.yaml");
      while (!stop.load()) {
        s.ticks = ++count;
        board.publish(s);
        std::this_thread::sleep_for(1ms);
      }
    });
  }
  ~Publisher() {
    stop = true;
    t.join();
  }
};

// A server on a fresh socket with a publisher that has published once.
struct Served {
  std::string path = temp_socket("status.sock");
  StatusBoard board;
  StatusServer server;
  std::unique_ptr<Publisher> pub;
  explicit Served(StatusServer::Limits limits) : server(board, limits) {
    REQUIRE(server.start(path).empty());
    pub = std::make_unique<Publisher>(board);
    while (pub->count.load() == 0) std::this_thread::sleep_for(1ms);
  }
  ~Served() { pub.reset(); }
};

}  // namespace

TEST_CASE("the socket answers status and json, and refuses anything else") {
  const std::string path = temp_socket("status.sock");
  StatusBoard board;
  StatusServer server(board);
  REQUIRE(server.start(path).empty());
  CHECK(ask(path, "status\n") == "error: the loop has not started yet\n");
  Publisher pub(board);
  while (pub.count.load() == 0) std::this_thread::sleep_for(1ms);
  CHECK(ask(path, "status\n").rfind("Version             : tcestd test", 0) == 0);
  CHECK(ask(path, "status\r\n").rfind("Version ", 0) == 0);
  const std::string j = ask(path, "json\n");
  CHECK(j.rfind("{\"version\":\"test\"", 0) == 0);
  CHECK(j.back() == '\n');
  CHECK(ask(path, "\x01\xff garbage\n").rfind("error: unknown request", 0) == 0);
  CHECK(ask(path, std::string(200, 'x')).rfind("error: request longer than 63 bytes", 0) == 0);
  CHECK(server.refused() == 2);
  // The socket: owner and group only.
  struct stat st {};
  REQUIRE(::stat(path.c_str(), &st) == 0);
  CHECK(S_ISSOCK(st.st_mode));
  CHECK((st.st_mode & 0777) == 0660);
  CHECK(st.st_gid == ::getegid());
}

TEST_CASE("an empty request is status, and only the first line is answered") {
  Served sv({2000, 2000});
  CHECK(ask(sv.path, "\n").rfind("Version ", 0) == 0);
  const int fd = connect_to(sv.path);  // the end of its stream before any byte
  REQUIRE(::shutdown(fd, SHUT_WR) == 0);
  CHECK(read_all(fd).rfind("Version ", 0) == 0);
  ::close(fd);
  CHECK(ask(sv.path, "json\nstatus\n").rfind("{\"version\"", 0) == 0);
  CHECK(ask(sv.path, "sta").empty());  // half a line: dropped at its deadline, unanswered
  CHECK(sv.server.refused() == 0);
  CHECK(sv.server.timed_out() == 1);
}

TEST_CASE("a client that never sends, or never reads, costs the server its deadline only") {
  Served sv({2000, 2000});
  const std::string& path = sv.path;
  const StatusServer& server = sv.server;
  Publisher& pub = *sv.pub;
  const int silent = connect_to(path);  // connects, never sends
  const int deaf = connect_to(path);    // asks, never reads
  REQUIRE(::send(deaf, "json\n", 5, MSG_NOSIGNAL) == 5);
  const int slow = connect_to(path);  // half a request, then nothing
  REQUIRE(::send(slow, "sta", 3, MSG_NOSIGNAL) == 3);
  const std::uint64_t before = pub.count.load();
  // Others are answered meanwhile, ahead of the stuck clients' deadlines, and the publisher
  // publishes on.
  const std::string r = ask(path, "status\n");
  CHECK(r.find("Ticks               : ") != std::string::npos);
  CHECK(server.timed_out() == 0);
  CHECK(eventually([&] { return pub.count.load() > before; }));
  // The silent and the slow one are dropped at the deadline; the deaf one got its reply into
  // its socket's buffer and was closed.
  CHECK(read_all(silent, 10000).empty());
  CHECK(read_all(slow, 10000).empty());
  CHECK(read_all(deaf, 10000).rfind("{\"version\"", 0) == 0);
  CHECK(server.timed_out() == 2);
  for (int fd : {silent, deaf, slow}) ::close(fd);
  CHECK(ask(path, "status\n").rfind("Version ", 0) == 0);
}

TEST_CASE("more clients than slots wait in the queue, then are answered") {
  Served sv({300, 300});
  const std::string& path = sv.path;
  const StatusServer& server = sv.server;
  int stuck[StatusServer::kClients];
  for (int& fd : stuck) fd = connect_to(path);
  // Every slot is held by a silent client: this one waits until one times out, and the others
  // time out in their turn (each at its own deadline: the count is waited for).
  CHECK(ask(path, "status\n").rfind("Version ", 0) == 0);
  CHECK(eventually([&] { return server.timed_out() == StatusServer::kClients; }));
  CHECK(server.timed_out() == StatusServer::kClients);
  for (int fd : stuck) ::close(fd);
}

TEST_CASE("a socket left by a process that is gone is replaced; a live one is not") {
  const std::string path = temp_socket("status.sock");
  StatusBoard board;
  {
    // A bound socket nobody listens on: what a killed daemon leaves.
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
    REQUIRE(::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0);
    ::close(fd);
  }
  StatusServer first(board);
  REQUIRE(first.start(path).empty());
  StatusServer second(board);
  CHECK(second.start(path).find("another process answers") != std::string::npos);
  const std::string file = temp_socket("plain");
  std::FILE* f = std::fopen(file.c_str(), "w");
  REQUIRE(f != nullptr);
  std::fclose(f);
  StatusServer third(board);
  CHECK(third.start(file) == "exists and is not a socket");
}

TEST_CASE("the socket's place: the option, else the runtime directory, else none") {
  CHECK(status_socket_path("/x/s.sock", "/run/tcestd/can0") == "/x/s.sock");
  CHECK(status_socket_path("", "/run/tcestd/can0:/run/other") == "/run/tcestd/can0/status.sock");
  CHECK(status_socket_path("", nullptr).empty());
  CHECK(status_socket_of_instance("can0") == "/run/tcestd/can0/status.sock");
}

TEST_CASE("the socket is removed when the server stops") {
  const std::string path = temp_socket("status.sock");
  StatusBoard board;
  {
    StatusServer server(board);
    REQUIRE(server.start(path).empty());
    CHECK(::access(path.c_str(), F_OK) == 0);
  }
  CHECK(::access(path.c_str(), F_OK) != 0);
}
