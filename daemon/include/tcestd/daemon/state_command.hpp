// `tcestd state show|reset|export|import`: the learned-state file for a service technician
// and a calibration engineer (docs/files.md, "Learned state commands").
#pragma once

#include <string>
#include <vector>

namespace tcestd::daemon {

/// Where `tcestd state --instance NAME` looks: ROOT/NAME/learned.state, ROOT the units'
/// StateDirectory=tcestd/%i parent.
inline constexpr const char* kDefaultStateRoot = "/var/lib/tcestd";

/// Runs `tcestd state ARGS...` (ARGS without "state"); returns the exit code (0 done, 1 failed
/// or refused, 2 usage). `usage` is the text printed after a usage error.
int run_state_command(const std::vector<std::string>& args, const char* usage);

}  // namespace tcestd::daemon
