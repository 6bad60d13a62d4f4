// A sink that keeps every line the logger writes, with the fields it was written with, for
// the tests of the log (tcestd/daemon/log.hpp).
#pragma once

#include <spdlog/sinks/base_sink.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "log/logger.hpp"

namespace tcestd::test {

class CaptureSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  struct Line {
    std::string logger;
    spdlog::level::level_enum level = spdlog::level::info;
    std::string text;
    std::string interface;
    bool has_ticks = false;
    std::uint64_t ticks = 0;
  };

  std::vector<Line> lines() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& m) override {
    Line l;
    l.logger.assign(m.logger_name.data(), m.logger_name.size());
    l.level = m.level;
    l.text.assign(m.payload.data(), m.payload.size());
    if (const daemon::log::Fields* f = daemon::log::detail::current_fields()) {
      l.interface = f->interface ? f->interface : "";
      l.has_ticks = f->has_ticks;
      l.ticks = f->ticks;
    }
    lines_.push_back(std::move(l));
  }
  void flush_() override {}

 private:
  std::vector<Line> lines_;
};

// The context of a daemon on can0 and can1 (/etc/tcestd/can0.yaml), as set_context builds it.
inline daemon::log::detail::Context two_interface_context() {
  daemon::log::detail::Context ctx;
  ctx.config_file = "TCESTD_CONFIG_FILE=/etc/tcestd/can0.yaml";
  ctx.interfaces = {"INTERFACE=can0", "INTERFACE=can1"};
  return ctx;
}

// Every line of the logger into a fresh CaptureSink, the level info from no source.
inline std::shared_ptr<CaptureSink> capture_log() {
  auto sink = std::make_shared<CaptureSink>();
  daemon::log::detail::use_sinks({sink});
  daemon::log::detail::reset_level();
  return sink;
}

}  // namespace tcestd::test
