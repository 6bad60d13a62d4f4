// libFuzzer: the Vector BLF reader. The input is a file (the "LOGG" header is put in front
// when it lacks one, so that the fuzzer spends its time on objects and containers), read
// twice: whole, and in pieces whose sizes come from the input. Both readings must end and
// give the same records, errors at the same offsets; every frame fits its kind.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "tcestd/can/blf_log.hpp"

using namespace tcestd::can;

namespace {

struct Seen {
  BlfStatus status;
  std::uint64_t time_or_offset;
  std::uint32_t id;
  std::uint8_t len;
};

std::vector<Seen> read(const std::vector<std::uint8_t>& file, std::size_t piece) {
  BlfReader reader;
  BlfRecord rec;
  std::vector<Seen> seen;
  std::size_t pos = 0;
  for (std::size_t guard = 0;; ++guard) {
    if (guard > 100 * file.size() + 1000) std::abort();  // the reader must always end
    const BlfStatus st = reader.next(rec);
    if (st == BlfStatus::kEnd) break;
    if (st == BlfStatus::kNeedInput) {
      if (pos == file.size()) {
        reader.finish();
      } else {
        const std::size_t n = std::min(piece, file.size() - pos);
        reader.feed(file.data() + pos, n);
        pos += n;
      }
      continue;
    }
    if (st == BlfStatus::kError) {
      if (reader.error_reason() == nullptr || reader.error_offset() > file.size()) std::abort();
      seen.push_back({st, reader.error_offset(), 0, 0});
      continue;
    }
    if (st == BlfStatus::kFrame) {
      const Frame& f = rec.frame;
      if (f.len > (f.fd ? kFdMaxLen : kClassicMaxLen)) std::abort();
      if (f.id > (f.extended ? kEffMask : kSffMask)) std::abort();
      if (rec.time_ns < 0) std::abort();
      seen.push_back({st, static_cast<std::uint64_t>(rec.time_ns), f.id, f.len});
    } else {
      seen.push_back({st, 0, rec.object_type, 0});
    }
  }
  return seen;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> file;
  if (size < 4 || std::memcmp(data, "LOGG", 4) != 0) {
    file.assign(blf::kFileHeaderSize, 0);
    std::memcpy(file.data(), "LOGG", 4);
    file[4] = static_cast<std::uint8_t>(blf::kFileHeaderSize);
  }
  file.insert(file.end(), data, data + size);
  const std::size_t piece = 1 + (size > 0 ? data[size - 1] % 97 : 0);
  const std::vector<Seen> whole = read(file, file.size() + 1);
  const std::vector<Seen> pieces = read(file, piece);
  if (whole.size() != pieces.size()) std::abort();
  for (std::size_t k = 0; k < whole.size(); ++k)
    if (whole[k].status != pieces[k].status ||
        whole[k].time_or_offset != pieces[k].time_or_offset || whole[k].id != pieces[k].id ||
        whole[k].len != pieces[k].len)
      std::abort();
  return 0;
}
