// The log (tcestd/daemon/log.hpp): levels and where they come from, the standard-error
// line, the journal's stream and the journal entry's fields.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "log/journal_sink.hpp"
#include "log/journal_stream.hpp"
#include "log/stderr_sink.hpp"
#include "log_capture.hpp"
#include "tcestd/daemon/log.hpp"

namespace dlog = tcestd::daemon::log;
using dlog::Level;
using dlog::LevelSource;

namespace {

// What `fd`'s pipe holds, read after the writer is done.
std::string drain(int fd) {
  std::string s;
  char buf[4096];
  ssize_t n;
  while ((n = ::read(fd, buf, sizeof buf)) > 0) s.append(buf, static_cast<std::size_t>(n));
  return s;
}

}  // namespace

TEST_CASE("the level drops the lines below it", "[log]") {
  auto sink = tcestd::test::capture_log();
  dlog::info("info {}", 1);
  dlog::warning("warning {}", 2);
  dlog::set_level(Level::kWarning, LevelSource::kCommandLine);
  dlog::info("hidden");
  dlog::warning("shown {}", 3);
  dlog::error("error {}", 4);
  dlog::set_level(Level::kOff, LevelSource::kCommandLine);
  dlog::error("hidden too");
  dlog::located(Level::kError, "f.yaml:1:2: hidden as well");
  const auto lines = sink->lines();
  REQUIRE(lines.size() == 4);
  CHECK(lines[0].text == "info 1");
  CHECK(lines[0].level == spdlog::level::info);
  CHECK(lines[1].text == "warning 2");
  CHECK(lines[2].text == "shown 3");
  CHECK(lines[3].level == spdlog::level::err);
  CHECK_FALSE(dlog::enabled(Level::kError));
  dlog::set_level(Level::kTrace, LevelSource::kCommandLine);
  CHECK(dlog::enabled(Level::kDebug));
  CHECK_FALSE(dlog::enabled(Level::kOff));
}

TEST_CASE("the command line's level wins over the configuration's", "[log]") {
  auto sink = tcestd::test::capture_log();
  tcestd::config::LoggingConfig quiet;
  quiet.level_given = true;
  quiet.level = Level::kError;
  dlog::set_level_from(quiet);
  CHECK(dlog::level() == Level::kError);
  dlog::warning("not written: the configuration says error");
  // A configuration without the key is the default, info.
  dlog::set_level_from(tcestd::config::LoggingConfig{});
  CHECK(dlog::level() == Level::kInfo);
  dlog::set_level(Level::kWarning, LevelSource::kCommandLine);
  dlog::set_level_from(quiet);  // a reload, say: the command line still wins
  CHECK(dlog::level() == Level::kWarning);
  dlog::warning("written: the command line says warning");
  const auto lines = sink->lines();
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].text == "written: the command line says warning");
}

TEST_CASE("level names: the configuration's and the command line's", "[log]") {
  Level l = Level::kInfo;
  for (const char* name : {"trace", "debug", "info", "warning", "error", "off"}) {
    REQUIRE(tcestd::config::parse_log_level(name, l));
    CHECK(std::string(tcestd::config::log_level_name(l)) == name);
  }
  l = Level::kDebug;
  CHECK_FALSE(tcestd::config::parse_log_level("warn", l));
  CHECK_FALSE(tcestd::config::parse_log_level("INFO", l));
  CHECK(l == Level::kDebug);
  CHECK(tcestd::config::log_level_list() == "trace | debug | info | warning | error | off");
}

TEST_CASE("standard error: `tcestd: message`, a located line as it is", "[log]") {
  int p[2];
  REQUIRE(::pipe(p) == 0);
  tcestd::test::capture_log();
  dlog::detail::use_sinks({std::make_shared<dlog::StderrSink>(p[1])});
  dlog::error("{}: not exported: {}", "st", "why");
  dlog::located(Level::kError, "cfg.yaml:3:7: expected a positive number");
  dlog::write(Level::kInfo, "ready: cfg.yaml, tick from the timer");
  dlog::write_line(p[1], 4, "tcestd", "overrun");  // the journal sink's fallback
  dlog::write_line(p[1], 3, "", "cfg.yaml:1:1: bad");
  ::close(p[1]);
  CHECK(drain(p[0]) ==
        "tcestd: st: not exported: why\n"
        "cfg.yaml:3:7: expected a positive number\n"
        "tcestd: ready: cfg.yaml, tick from the timer\n"
        "<4>tcestd: overrun\n"
        "<3>cfg.yaml:1:1: bad\n");
  ::close(p[0]);
  tcestd::test::capture_log();
}

TEST_CASE("the journal's stream is $JOURNAL_STREAM's device and inode", "[log]") {
  char path[] = "/tmp/tcestd-journal-stream-XXXXXX";
  const int fd = ::mkstemp(path);
  REQUIRE(fd >= 0);
  struct stat st {};
  REQUIRE(::fstat(fd, &st) == 0);
  const std::string same = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  const std::string other = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino + 1);
  CHECK(dlog::is_journal_stream(same.c_str(), fd));
  CHECK_FALSE(dlog::is_journal_stream(other.c_str(), fd));
  CHECK_FALSE(dlog::is_journal_stream(nullptr, fd));
  for (const char* bad : {"", ":", "12", "12:", ":34", "12:34x", "x:1", "12 :34"})
    CHECK_FALSE(dlog::is_journal_stream(bad, fd));
  int p[2];
  REQUIRE(::pipe(p) == 0);
  CHECK_FALSE(dlog::is_journal_stream(same.c_str(), p[1]));  // standard error sent elsewhere
  ::close(p[0]);
  ::close(p[1]);
  ::close(fd);
  ::unlink(path);
}

namespace {

std::vector<std::string> fields_of(const dlog::JournalEntry& e) {
  std::vector<std::string> v;
  for (int i = 0; i < e.size(); ++i) v.emplace_back(e.field(static_cast<std::size_t>(i)));
  return v;
}

}  // namespace

TEST_CASE("a journal entry: message, priority, identifier, configuration, interface, ticks",
          "[log]") {
  const dlog::detail::Context ctx = tcestd::test::two_interface_context();
  dlog::JournalEntry e;
  dlog::Fields f;
  f.interface = "can1";
  f.has_ticks = true;
  f.ticks = 123456;
  e.build(spdlog::level::warn, "can1: transmit queue full: output frame dropped", &f, ctx);
  CHECK(fields_of(e) == std::vector<std::string>{
                            "MESSAGE=can1: transmit queue full: output frame dropped", "PRIORITY=4",
                            "SYSLOG_IDENTIFIER=tcestd", "TCESTD_CONFIG_FILE=/etc/tcestd/can0.yaml",
                            "INTERFACE=can1", "TCESTD_TICKS=123456"});
  // A line about no interface names each of the daemon's; no ticks outside the loop.
  e.build(spdlog::level::info, "ready: /etc/tcestd/can0.yaml", nullptr, ctx);
  CHECK(fields_of(e) == std::vector<std::string>{"MESSAGE=ready: /etc/tcestd/can0.yaml",
                                                 "PRIORITY=6", "SYSLOG_IDENTIFIER=tcestd",
                                                 "TCESTD_CONFIG_FILE=/etc/tcestd/can0.yaml",
                                                 "INTERFACE=can0", "INTERFACE=can1"});
  // A tool's line: no context, the priority of each level.
  e.build(spdlog::level::err, "st: not exported", nullptr, dlog::detail::Context{});
  CHECK(fields_of(e) == std::vector<std::string>{"MESSAGE=st: not exported", "PRIORITY=3",
                                                 "SYSLOG_IDENTIFIER=tcestd"});
  CHECK(dlog::syslog_priority(spdlog::level::debug) == 7);
  CHECK(dlog::syslog_priority(spdlog::level::trace) == 7);
  CHECK(dlog::syslog_priority(spdlog::level::critical) == 2);
  // A message on several lines is one field: sd_journal_sendv sends it with its length.
  e.build(spdlog::level::err, "in.json:2:3: bad\nnothing written", nullptr, ctx);
  CHECK(e.field(0) == "MESSAGE=in.json:2:3: bad\nnothing written");
}

TEST_CASE("set_context: the configuration file and each interface once", "[log]") {
  dlog::set_context("/etc/tcestd/can0.yaml", {"can0", "can1", "can0"});
  {
    std::lock_guard<std::mutex> lock(dlog::detail::context_mutex());
    CHECK(dlog::detail::context().config_file == "TCESTD_CONFIG_FILE=/etc/tcestd/can0.yaml");
    CHECK(dlog::detail::context().interfaces ==
          std::vector<std::string>{"INTERFACE=can0", "INTERFACE=can1"});
  }
  dlog::set_context("", {});
  std::lock_guard<std::mutex> lock(dlog::detail::context_mutex());
  CHECK(dlog::detail::context().config_file.empty());
  CHECK(dlog::detail::context().interfaces.empty());
}
