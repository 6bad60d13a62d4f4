// Numbers appended to text as the DBC writer (dbc_writer.cpp) and the JSON dump (dbc_dump.cpp)
// print them: std::to_chars, so the text is independent of the locale and a double is the
// shortest form that reads back to the same value.
#pragma once

#include <charconv>
#include <string>
#include <system_error>

namespace tcestd::can::chars {

inline void append_shortest(std::string& out, double value) {
  char buffer[32];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  if (ec == std::errc()) out.append(buffer, ptr);
}

template <typename Int>
void append_int(std::string& out, Int value) {
  char buffer[24];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  if (ec == std::errc()) out.append(buffer, ptr);
}

}  // namespace tcestd::can::chars
