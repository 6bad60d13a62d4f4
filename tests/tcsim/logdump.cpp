// tcsim_logdump: print every frame of a candump log as the project's reader sees it, one line
// per frame, in the form readback.py prints python-can's view: `seconds.micros id ext len hex`.
// Used by readback.sh to compare the two readers frame for frame.
#include <cstdio>
#include <fstream>
#include <string>

#include "tcestd/can/candump_log.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: tcsim_logdump LOG\n");
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::perror(argv[1]);
    return 1;
  }
  std::string line;
  int n = 0;
  tcestd::can::LogRecord rec;
  while (std::getline(in, line)) {
    ++n;
    const auto r = tcestd::can::parse_log_line(line, rec);
    if (r.status == tcestd::can::LineStatus::kSkip) continue;
    if (r.status == tcestd::can::LineStatus::kError) {
      std::fprintf(stderr, "%s:%d:%d: %s\n", argv[1], n, r.column, r.reason);
      return 1;
    }
    std::printf("%lld.%06lld %X %d %d ", static_cast<long long>(rec.time_ns / 1'000'000'000),
                static_cast<long long>(rec.time_ns % 1'000'000'000 / 1000), rec.frame.id,
                rec.frame.extended ? 1 : 0, rec.frame.len);
    for (int k = 0; k < rec.frame.len; ++k) std::printf("%02X", rec.frame.data[k]);
    std::printf("\n");
  }
  return 0;
}
