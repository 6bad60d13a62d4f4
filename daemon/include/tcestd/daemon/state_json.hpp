// The learned-state file as JSON, for `tcestd state export` and `import` (docs/files.md,
// "Learned state commands"): every field of the binary file (learned_state.hpp), named, with
// its unit in the name where it has one, read back as strictly as the binary reader.
#pragma once

#include <string>

#include "tcestd/daemon/learned_state.hpp"

namespace tcestd::daemon {

/// The version of the JSON layout below ("format_version").
inline constexpr int kStateJsonVersion = 1;

/// The JSON text of `f` (two-space indentation, a newline at the end). Doubles are written
/// in their shortest form that reads back to the same bits. False with `why` when a value
/// has no JSON form (not finite) or the file would not read back to the same bytes.
bool learned_state_to_json(const LearnedStateFile& f, std::string& out, std::string& why);

/// Reads a document `learned_state_to_json` writes: RFC 8259 JSON (no comments, no
/// trailing commas, no duplicate keys), every key known and present (null where a part is
/// absent), each value of its type and range, and the schema's parts as that schema has
/// them. On failure returns false with `error` "NAME:line:col: what was expected".
bool learned_state_from_json(const std::string& text, const std::string& name,
                             LearnedStateFile& out, std::string& error);

/// `s` as a JSON string, quotes included (control characters as \uXXXX).
std::string json_string(const std::string& s);
/// `n` bytes as lower-case hex digits, the first byte first.
std::string hex_string(const std::uint8_t* b, std::size_t n);

}  // namespace tcestd::daemon
