// The words and characters of the DBC format that the reader (dbc_parser.cpp, dbc_scanner.hpp)
// and the writer (dbc_writer.cpp) share.
#pragma once

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <string_view>

namespace tcestd::can::dbc {

// Bit 31 of a BO_ id marks an extended (29-bit) identifier.
inline constexpr std::uint32_t kExtendedFlag = 0x80000000u;
// DBC's spelling of "no node": kept out of the structs so an empty list means "none".
inline constexpr std::string_view kNoNode = "Vector__XXX";

// Every statement keyword of the format: the reader resynchronises at lines starting with one.
// clang-format off
inline constexpr std::string_view kKeywords[] = {
    "VERSION", "NS_", "NS_DESC_", "BS_", "BU_", "BO_", "SG_", "CM_", "BA_DEF_", "BA_", "VAL_",
    "CAT_DEF_", "CAT_", "FILTER", "BA_DEF_DEF_", "EV_DATA_", "ENVVAR_DATA_", "SGTYPE_",
    "SGTYPE_VAL_", "BA_DEF_SGTYPE_", "BA_SGTYPE_", "SIG_TYPE_REF_", "VAL_TABLE_", "SIG_GROUP_",
    "SIG_VALTYPE_", "SIGTYPE_VALTYPE_", "BO_TX_BU_", "BA_DEF_REL_", "BA_REL_", "BA_DEF_DEF_REL_",
    "BU_SG_REL_", "BU_EV_REL_", "BU_BO_REL_", "SG_MUL_VAL_", "EV_", "ENVVAR_"};
// clang-format on

inline bool is_keyword(std::string_view word) {
  return std::find(std::begin(kKeywords), std::end(kKeywords), word) != std::end(kKeywords);
}

inline bool is_ident_start(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
}
inline bool is_ident_char(char c) {
  return is_ident_start(c) || (c >= '0' && c <= '9');
}
inline bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
// '\r' counts as a blank so that CRLF files read like LF files.
inline bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

inline std::uint32_t raw_id(std::uint32_t id, bool extended) {
  return extended ? id | kExtendedFlag : id;
}

}  // namespace tcestd::can::dbc
