// Whether standard error is the journal's stream. systemd sets $JOURNAL_STREAM to the
// device and inode of the stream it connects a service's output to (systemd.exec(5)); a
// program whose standard error is that stream logs to the journal natively instead. The
// check compares the identity, not only the variable's presence: a tool started from a
// service's shell inherits the variable with its standard error sent elsewhere (a pipe, a
// file, a terminal), and its lines belong there. $INVOCATION_ID would say only that some
// ancestor is a service, not where this standard error goes.
#pragma once

namespace tcestd::daemon::log {

/// True when `journal_stream` ($JOURNAL_STREAM, "DEVICE:INODE" in decimal) names the file
/// open on `fd`; false when it is null, malformed, or names another file.
bool is_journal_stream(const char* journal_stream, int fd);

}  // namespace tcestd::daemon::log
