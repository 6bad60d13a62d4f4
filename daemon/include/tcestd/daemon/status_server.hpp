// The status socket of `tcestd run` (docs/live.md, "Status"): a Unix stream socket served by a
// thread of its own, never by the loop. Each connection sends one request line ("status" or
// "json"), gets one reply formatted from the latest snapshot the loop published
// (StatusBoard), and is closed. A client has a deadline to send its line and another to take
// its reply; one that misses either, sends more than a line or sends garbage is dropped, and
// costs the server at most those deadlines: the loop never waits for the server.
#pragma once

#include <pthread.h>
#include <sys/un.h>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "tcestd/daemon/status_board.hpp"
#include "tcestd/daemon/status_format.hpp"

namespace tcestd::daemon {

/// The socket's name inside the unit's RuntimeDirectory=.
inline constexpr const char* kStatusSocketName = "status.sock";
/// The folder of the units' runtime folders (RuntimeDirectory=tcestd/%i).
inline constexpr const char* kStatusRuntimeRoot = "/run/tcestd";

/// Where `tcestd run` listens: `--status-socket`, else status.sock in the first folder of
/// systemd's $RUNTIME_DIRECTORY, else "" (no socket).
std::string status_socket_path(const std::string& option, const char* runtime_directory_env);
/// The socket of the unit's instance `name` (tcestd@NAME): /run/tcestd/NAME/status.sock.
std::string status_socket_of_instance(const std::string& name);
/// `path` as a Unix socket's address; false when it is empty or does not fit sun_path.
bool status_socket_address(const std::string& path, sockaddr_un& a);

class StatusServer {
 public:
  struct Limits {
    int request_ms = 2000;  ///< from accept to the request line's end
    int reply_ms = 2000;    ///< from the request to the reply's last byte taken
  };
  static constexpr std::size_t kRequestMax = 64;  ///< a longer line is refused
  static constexpr std::size_t kClients = 4;      ///< connections served at once
  static constexpr int kStopPollMs = 200;         ///< the longest poll(2): the stop flag's delay

  explicit StatusServer(StatusBoard& board, Limits limits);
  explicit StatusServer(StatusBoard& board) : StatusServer(board, Limits{}) {}
  /// Stops the thread and joins it (always: the eventfd wakes it at once, the stop flag within
  /// kStopPollMs should the eventfd refuse the write), closes the socket and removes its name.
  ~StatusServer();
  StatusServer(const StatusServer&) = delete;
  StatusServer& operator=(const StatusServer&) = delete;

  /// Binds `path` (mode 0660: the owner and the process's group may connect; a socket left
  /// there by a process that is gone is replaced) and starts the thread. Call it with the
  /// signals the loop takes blocked: the thread inherits the mask. "" when it answers, else
  /// why not.
  std::string start(const std::string& path);

  std::uint64_t served() const { return served_.load(); }        ///< replies sent in full
  std::uint64_t refused() const { return refused_.load(); }      ///< bad or too long requests
  std::uint64_t timed_out() const { return timed_out_.load(); }  ///< deadlines missed

 private:
  struct Client {
    int fd = -1;
    std::int64_t deadline_ns = 0;
    std::array<char, kRequestMax> request{};
    std::size_t request_n = 0;
    bool replying = false;
    std::size_t sent = 0, reply_n = 0;
    std::unique_ptr<char[]> reply;
  };

  static void* thread_main(void* self);
  void serve();
  void accept_one(std::int64_t now);
  void on_readable(Client& c, std::int64_t now);
  void answer(Client& c, std::int64_t now);
  void send_some(Client& c);
  void drop(Client& c);

  StatusBoard& board_;
  Limits limits_;
  std::string path_;
  int listen_ = -1;
  int wake_ = -1;  ///< eventfd: the destructor's stop
  pthread_t thread_{};
  bool running_ = false;
  std::atomic<bool> stop_{false};  ///< the destructor's stop, read at each wake-up
  std::array<Client, kClients> clients_;
  StatusSnapshot snap_{};
  std::atomic<std::uint64_t> served_{0}, refused_{0}, timed_out_{0};
};

}  // namespace tcestd::daemon
