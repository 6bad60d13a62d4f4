// Reader for DBC files (the Vector CANdb++ text format) into plain structs.
//
// Understood: VERSION, NS_, BS_, BU_, BO_ (messages), SG_ (signals: Intel/Motorola, sign,
// factor, offset, min/max, unit, receivers, multiplexor `M` and multiplexed `m<k>` markers),
// CM_ (comments, also multi-line), BA_DEF_/BA_DEF_DEF_/BA_ (attributes: GenMsgCycleTime is
// read into the message's cycle time), VAL_ / VAL_TABLE_ (value descriptions), SG_MUL_VAL_
// (extended multiplexing), SIG_VALTYPE_ (IEEE float signals), and the other sections are
// skipped statement by statement. A BO_ id with bit 31 set (extended) must carry a 29-bit
// identifier; the pseudo-message VECTOR__INDEPENDENT_SIG_MSG is skipped whatever its id.
//
// Every departure from the format is reported with its position, and the reader goes on with
// what it could read (docs/dbc.md): names that begin with a digit, a lowercase `m` multiplexor,
// a CM_ or VAL_ without its ';', a signal whose bits leave its frame (dropped), a statement
// about a message or signal the file does not define (ignored). Each report names the messages
// it concerns, so that a caller can refuse a file only for the messages it uses. The reader
// takes text, not a file: it does no I/O, so the daemon, the configuration loader and the
// fuzzer feed it the same way.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tcestd/can/signal_codec.hpp"

namespace tcestd::can {

struct DbcSignal {
  std::string name;
  SignalLayout layout;
  double minimum = 0.0;  ///< [min|max] of the SG_ line; both 0 means "no range given"
  double maximum = 0.0;
  std::string unit;
  std::vector<std::string> receivers;
  bool is_multiplexor = false;  ///< `M`
  bool is_multiplexed = false;  ///< `m<k>` (or `m<k>M`)
  std::uint32_t multiplex_value = 0;
  /// Extended multiplexing (SG_MUL_VAL_): the multiplexor this signal depends on and the raw
  /// value ranges [first, last] in which it is present. Empty: the message's `M` signal, at
  /// multiplex_value.
  std::string multiplexor;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> multiplex_ranges;
  std::string comment;
  std::map<std::int64_t, std::string> value_descriptions;  ///< from VAL_
  int line = 0;                                            ///< line of the SG_ statement
};

struct DbcMessage {
  /// Identifier without the extended flag. Above 0x7FF without the flag it is kept as written
  /// (Toyota's 0x4xxxxxxx gateway frames, 29-bit ids of VW and GM files written without the
  /// flag): no standard frame carries it, and the configuration loader refuses an input that
  /// names such a message.
  std::uint32_t id = 0;
  bool extended = false;  ///< bit 31 of the BO_ id set in the file
  std::string name;
  std::uint8_t length = 0;  ///< payload bytes (DLC of the BO_ line; up to 64 for FD)
  std::string transmitter;
  std::vector<DbcSignal> signals;
  int cycle_time_ms = 0;  ///< BA_ "GenMsgCycleTime" if given, else 0
  std::string comment;
  int line = 0;  ///< line of the BO_ statement

  const DbcSignal* find_signal(std::string_view signal_name) const;
};

struct DbcError {
  int line = 0;
  int column = 0;
  std::string message;  ///< what was expected, e.g. "expected '|' after start bit"
  /// Names of the messages the problem concerns (the BO_ and its SG_ lines, or the message a
  /// CM_/BA_/VAL_ names); empty when it concerns no message the file defines.
  std::vector<std::string> messages;
};

struct DbcDatabase {
  std::string version;
  std::vector<std::string> nodes;
  std::vector<DbcMessage> messages;

  const DbcMessage* find_message(std::string_view message_name) const;
  const DbcMessage* find_message(std::uint32_t id, bool extended) const;
  std::size_t signal_count() const;
};

struct DbcParseResult {
  DbcDatabase db;
  /// Every departure from the format, in file order; empty when the text follows it exactly.
  /// `db` holds what was read around them.
  std::vector<DbcError> errors;
  bool ok() const { return errors.empty(); }
};

/// Parse DBC text. Errors are collected with line and column (1-based); the reader goes on
/// after a bad statement so that one pass reports them all. Statements that refer to a
/// message or signal that does not exist (CM_, BA_, VAL_) are errors too.
DbcParseResult parse_dbc(std::string_view text);

/// True when the signal is carried by this payload: always for a signal that is not
/// multiplexed; for a multiplexed one, when its multiplexor (itself present) has a raw value
/// of multiplex_value, or one inside multiplex_ranges under extended multiplexing.
bool signal_present(const DbcMessage& m, const DbcSignal& s, const std::uint8_t* data,
                    std::uint8_t len);

/// The signal's physical value when signal_present() and decode() both give one.
std::optional<double> decode_signal(const DbcMessage& m, const DbcSignal& s,
                                    const std::uint8_t* data, std::uint8_t len);

/// Write a database back as DBC text (used by `tcestd dbc` for the output frames).
std::string format_dbc(const DbcDatabase& db);

}  // namespace tcestd::can
