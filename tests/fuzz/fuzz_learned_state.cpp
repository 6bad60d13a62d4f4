// libFuzzer: the learned-state decoder on any bytes. It must never crash nor read outside the
// input (libFuzzer hands over a buffer exactly `size` long, so ASan sees a read past it). The
// input is decoded with the identity its own header names (bytes 24-39) and with a fixed one;
// then a copy whose CRC field is set to the CRC of its bytes (for the schema it claims), so
// that mutated payloads reach the layout's checks instead of stopping at the CRC. A file that
// decodes re-encodes (the current schema) into one that decodes to the same state: the same
// bytes again when encoded once more; a schema-5 file that decodes is its own one encoding.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "tcestd/daemon/learned_state.hpp"

using namespace tcestd;

namespace {

std::uint64_t u64_at(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= std::uint64_t(p[k]) << (8 * k);
  return v;
}

void round_trip(const daemon::DecodedLearnedState& d, const daemon::LearnedStateIdentity& id) {
  const std::vector<std::uint8_t> once = daemon::encode_learned_state(d.state, id, d.sequence);
  if (once.empty()) std::abort();  // a decoded state always fits the layout
  const daemon::DecodedLearnedState again =
      daemon::decode_learned_state(once.data(), once.size(), id);
  if (!again.ok || again.sequence != d.sequence) std::abort();
  // Byte equality of the encodings is equality of every field, NaNs included.
  if (daemon::encode_learned_state(again.state, id, again.sequence) != once) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  daemon::LearnedStateIdentity own;
  if (size >= 40) {
    own.vehicle = u64_at(data + 24);
    own.axis = u64_at(data + 32);
  }
  const daemon::DecodedLearnedState d = daemon::decode_learned_state(data, size, own);
  if (d.ok) round_trip(d, own);
  if (d.ok && d.file.version == 5 &&
      daemon::encode_learned_state_file(d.file) != std::vector<std::uint8_t>(data, data + size))
    std::abort();
  if (!d.ok && d.why.empty()) std::abort();  // every refusal names its check

  daemon::LearnedStateIdentity fixed;
  fixed.vehicle = 1;
  fixed.axis = 2;
  const daemon::DecodedLearnedState f = daemon::decode_learned_state(data, size, fixed);
  if (f.ok) round_trip(f, fixed);

  if (size < daemon::kLearnedStateHeaderSize) return 0;
  // An exact-size copy, so ASan still sees a read past its end.
  auto* copy = static_cast<std::uint8_t*>(std::malloc(size));
  std::memcpy(copy, data, size);
  std::memset(copy + 40, 0, 4);
  const std::uint32_t version = std::uint32_t(copy[8]) | std::uint32_t(copy[9]) << 8 |
                                std::uint32_t(copy[10]) << 16 | std::uint32_t(copy[11]) << 24;
  const std::uint32_t crc = daemon::learned_state_crc(copy, size, version);
  for (int k = 0; k < 4; ++k) copy[40 + k] = static_cast<std::uint8_t>(crc >> (8 * k));
  const daemon::DecodedLearnedState c = daemon::decode_learned_state(copy, size, own);
  if (c.ok) round_trip(c, own);
  std::free(copy);
  return 0;
}
