// What the DBC reader made of a file, as `tcestd dbc-dump` shows it (docs/dbc.md): a text for
// people, in the manner of `cantools dump`, and a JSON object for programs. Strings only: the
// caller reads the file and writes the result.
#pragma once

#include <string>
#include <string_view>

#include "tcestd/can/dbc.hpp"

namespace tcestd::can {

/// Per message its id (hex), name, length, cycle time and transmitter; per signal its start
/// bit (DBC notation), length, byte order, sign, factor, offset, range, unit, multiplexing and
/// value table; then the warnings as `file:line:col: message`.
std::string dump_dbc_text(const DbcParseResult& r, std::string_view file_name);

/// One object: {"messages": [{"id", "extended", "name", "length", "signals": [{"name",
/// "start_bit", "length", "byte_order": "intel"|"motorola", "signed", "factor", "offset",
/// "minimum", "maximum", "unit"}]}], "warnings": [{"line", "column", "message"}]}. Bytes of
/// a name or unit that are not UTF-8 are taken as Latin-1, so the text is always valid JSON.
std::string dump_dbc_json(const DbcParseResult& r);

}  // namespace tcestd::can
