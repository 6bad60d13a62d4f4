// tcestd's own frames with a rolling counter and a checksum (`outputs.protection`,
// docs/outputs.md "Protected frames"): the same messages at the same identifiers, each
// with 52 bits of signals, a 4-bit counter in bits 52-55 and an 8-bit checksum in byte 7.
#pragma once

#include "tcestd/can/dbc.hpp"

namespace tcestd::config {

/// The layout as a DBC database, read once from its text: messages in the order of the own
/// frames (TORQUE, SPEED, CLUTCH, HEALTH, BUS, FRICTION, COMMAND, INTEGRITY) with
/// identifiers 0..7 (offsets the loader replaces with the configured identifiers). Every
/// signal is named after the quantity it carries, except TcFrameCounter and TcFrameCrc.
const can::DbcDatabase& protected_layout();

inline constexpr const char* kFrameCounterSignal = "TcFrameCounter";
inline constexpr const char* kFrameCrcSignal = "TcFrameCrc";

}  // namespace tcestd::config
