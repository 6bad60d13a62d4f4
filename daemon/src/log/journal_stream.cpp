#include "journal_stream.hpp"

#include <sys/stat.h>

#include <charconv>
#include <cstdint>
#include <cstring>

namespace tcestd::daemon::log {

bool is_journal_stream(const char* journal_stream, int fd) {
  if (journal_stream == nullptr) return false;
  const char* end = journal_stream + std::strlen(journal_stream);
  std::uint64_t dev = 0, ino = 0;
  auto [p, ec] = std::from_chars(journal_stream, end, dev);
  if (ec != std::errc() || p == end || *p != ':') return false;
  auto [q, ec2] = std::from_chars(p + 1, end, ino);
  if (ec2 != std::errc() || q != end) return false;
  struct stat st {};
  if (::fstat(fd, &st) != 0) return false;
  return static_cast<std::uint64_t>(st.st_dev) == dev &&
         static_cast<std::uint64_t>(st.st_ino) == ino;
}

}  // namespace tcestd::daemon::log
