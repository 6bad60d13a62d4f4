// `tcestd check-config`: a configuration loaded and checked, its DBC warnings counted.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "cli.hpp"
#include "tcestd/can/dbc.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/output_frames.hpp"
#include "tcestd/daemon/output_schedule.hpp"
#include "tcestd/daemon/provenance.hpp"

namespace cli {

namespace {

// The first DBC warnings of check-config, then how many there are in all.
void print_dbc_warnings(const std::vector<tcestd::config::ConfigError>& warnings) {
  constexpr std::size_t kListed = 10;
  for (std::size_t i = 0; i < warnings.size() && i < kListed; ++i)
    std::printf("%s:%d:%d: warning: %s\n", warnings[i].file.c_str(), warnings[i].line,
                warnings[i].column, warnings[i].message.c_str());
  if (warnings.size() > kListed) std::printf("... and %zu more\n", warnings.size() - kListed);
  if (!warnings.empty())
    std::printf(
        "%zu DBC warnings in statements the configuration does not use "
        "(--strict-dbc makes them errors)\n",
        warnings.size());
}

}  // namespace

int cmd_check_config(const std::vector<std::string>& args) {
  if (args.size() != 1) return usage_error("check-config takes one configuration file");
  tcestd::config::Config c;
  std::vector<tcestd::config::ConfigError> warnings;
  if (!load(args[0], c, &warnings)) return kExitUsage;
  print_dbc_warnings(warnings);
  std::size_t roles = 0;
  for (const auto& r : c.inputs) roles += r.configured ? 1 : 0;
  // The layers, the named file first: what lies over what, and where each came from.
  for (std::size_t i = 1; i < c.layers.size(); ++i)
    std::printf("%s: over base %s\n", c.layers[i - 1].path.c_str(), c.layers[i].path.c_str());
  for (const auto& layer : c.layers)
    for (const std::string& line : layer.provenance)
      std::printf("%s: provenance: %s\n", layer.path.c_str(), line.c_str());
  std::printf("%s: valid (%zu input roles, tick %s)\n", args[0].c_str(), roles,
              c.tick.triggered ? "on a trigger frame" : "at a fixed period");
  // The outputs: their messages and the load they put on their bus.
  {
    const tcestd::daemon::OutputFrames frames(c.outputs);
    if (c.outputs.listen_only)
      std::printf("%s: outputs: listen-only, nothing is sent on %s\n", args[0].c_str(),
                  c.outputs.interface.c_str());
    else
      std::printf(
          "%s: outputs: %zu messages on %s (%s), bus load %.1f %% of %.0f bit/s "
          "(limit %g %%)\n",
          args[0].c_str(), frames.count(), c.outputs.interface.c_str(),
          c.outputs.mapped.empty() ? "tcestd's own layout"
                                   : ("DBC " + c.outputs.mapped_dbc).c_str(),
          tcestd::daemon::output_bus_load_percent(c.outputs, frames.dbc()), c.outputs.bitrate_bps,
          c.outputs.bus_load_limit_percent);
    for (const tcestd::config::OutputMessage& m : c.outputs.mapped)
      for (const tcestd::can::DbcSignal& sig : m.message.signals) {
        const bool placed = std::any_of(m.signals.begin(), m.signals.end(),
                                        [&](const auto& x) { return x.signal.name == sig.name; });
        const bool sealed =
            (m.integrity.counter.present &&
             m.integrity.counter.field.start_bit == sig.layout.start_bit &&
             m.integrity.counter.field.length == sig.layout.length) ||
            (m.integrity.checksum.algorithm != tcestd::can::ChecksumAlgorithm::kNone &&
             m.integrity.checksum.field.start_bit == sig.layout.start_bit &&
             m.integrity.checksum.field.length == sig.layout.length);
        if (!placed && !sealed)
          std::printf("%s: outputs: %s.%s carries no quantity: sent as raw 0\n", args[0].c_str(),
                      m.message.name.c_str(), sig.name.c_str());
      }
  }
  // What each checked message carries (docs/configuration.md "Message integrity").
  for (const tcestd::config::MessageIntegrity& m : c.integrity)
    std::printf(
        "%s: integrity of %s (0x%X): %s%s%s\n", args[0].c_str(), m.name.c_str(), m.id,
        m.spec.counter.present ? "counter" : "",
        m.spec.counter.present && m.spec.checksum.algorithm != tcestd::can::ChecksumAlgorithm::kNone
            ? " and "
            : "",
        m.spec.checksum.algorithm != tcestd::can::ChecksumAlgorithm::kNone
            ? tcestd::can::checksum_algorithm_name(m.spec.checksum.algorithm)
            : "");
  return kExitOk;
}

}  // namespace cli
