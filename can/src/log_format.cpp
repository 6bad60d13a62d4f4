#include "tcestd/can/log_format.hpp"

namespace tcestd::can {
namespace {

bool starts_with_word(std::string_view line, std::string_view word) {
  if (line.size() < word.size()) return false;
  for (std::size_t k = 0; k < word.size(); ++k) {
    char c = line[k];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != word[k]) return false;
  }
  return line.size() == word.size() || line[word.size()] == ' ' || line[word.size()] == '\t';
}

}  // namespace

LogFormat detect_log_format(std::string_view head) {
  if (head.substr(0, 4) == "LOGG") return LogFormat::kBlf;
  if (head.substr(0, 3) == "\xEF\xBB\xBF") head.remove_prefix(3);  // a UTF-8 byte order mark
  while (!head.empty()) {
    const std::size_t nl = head.find('\n');
    std::string_view line = head.substr(0, nl);
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.remove_suffix(1);
    if (!line.empty() && line.substr(0, 2) != "//") {
      return starts_with_word(line, "date") || starts_with_word(line, "base") ? LogFormat::kAsc
                                                                              : LogFormat::kCandump;
    }
    if (nl == std::string_view::npos) break;
    head.remove_prefix(nl + 1);
  }
  return LogFormat::kCandump;
}

const char* log_format_name(LogFormat f) {
  switch (f) {
    case LogFormat::kAsc:
      return "ASC";
    case LogFormat::kBlf:
      return "BLF";
    default:
      return "candump";
  }
}

}  // namespace tcestd::can
