// libFuzzer: the message-integrity checker. The first bytes choose a specification (counter
// position and width, algorithm, checksum position, covered bytes, init, xor-out, identifier,
// length and data IDs), the rest is a frame. A specification that integrity_error() accepts
// must check without reading outside the payload; sealing the frame must make it pass, and
// the counter that follows must be accepted while a repeat is refused.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "tcestd/can/integrity.hpp"

using namespace tcestd::can;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 16) return 0;
  IntegritySpec s;
  s.counter.present = (data[0] & 1) != 0;
  s.counter.field.start_bit = static_cast<std::uint16_t>((data[1] | data[2] << 8) % 512);
  s.counter.field.length = static_cast<std::uint8_t>(data[3] % 17);
  s.counter.field.order = (data[0] & 2) ? ByteOrder::kMotorola : ByteOrder::kIntel;
  s.counter.step = static_cast<std::uint16_t>(1 + data[4] % 4);
  s.counter.wrap = static_cast<std::uint16_t>(data[5] | (data[0] & 0x80 ? data[6] << 8 : 0));
  s.checksum.algorithm = static_cast<ChecksumAlgorithm>(data[7] % 6);
  s.checksum.field.start_bit = static_cast<std::uint16_t>((data[8] | data[9] << 8) % 512);
  s.checksum.field.length = static_cast<std::uint8_t>(data[10] % 17);
  s.checksum.field.order = (data[0] & 4) ? ByteOrder::kMotorola : ByteOrder::kIntel;
  std::memcpy(&s.checksum.covered_bytes, data + 11, 4);
  s.checksum.init = data[15];
  s.checksum.include_id = (data[0] & 8) != 0;
  s.checksum.include_length = (data[0] & 16) != 0;
  s.checksum.has_data_id = (data[0] & 32) != 0;
  s.checksum.data_id = static_cast<std::uint16_t>(data[1] << 8 | data[15]);
  s.checksum.data_id_by_counter = (data[0] & 64) != 0;
  for (std::size_t k = 0; k < kDataIdListSize; ++k)
    s.checksum.data_id_list[k] = static_cast<std::uint8_t>(data[k % size] ^ k);
  const std::size_t have = size - 16;
  Frame f;
  f.id = (data[1] | data[2] << 8 | std::uint32_t(data[3]) << 16) & kEffMask;
  f.extended = f.id > kSffMask;
  f.fd = have > 8;
  f.len = static_cast<std::uint8_t>(have > kFdMaxLen ? kFdMaxLen : have);
  std::memcpy(f.data.data(), data + 16, f.len);

  // Any frame against any specification the configuration would accept for this length:
  // a verdict, never a crash or a read beyond f.data (ASan, UBSan).
  if (integrity_error(s, f.len) != nullptr) return 0;
  CounterState st;
  check_frame(s, f, st);

  Frame sealed = f;
  const std::uint16_t c =
      s.counter.present ? static_cast<std::uint16_t>(data[4] % (s.counter.wrap + 1u)) : 0;
  seal_frame(s, sealed, c);
  CounterState fresh;
  if (!accepted(check_frame(s, sealed, fresh).verdict)) std::abort();
  if (s.counter.present) {
    if (check_frame(s, sealed, fresh).verdict != IntegrityVerdict::kRepeated) std::abort();
    Frame next = sealed;
    seal_frame(s, next, next_counter(s.counter, c));
    if (check_frame(s, next, fresh).verdict != IntegrityVerdict::kOk) std::abort();
  }
  return 0;
}
