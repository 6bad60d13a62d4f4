// libFuzzer: the frame decoder. The first bytes choose a signal layout (start bit, length,
// byte order, sign, factor, payload length), the rest is the payload: a layout that passes
// layout_error() must decode without reading outside the payload, and encoding the decoded
// value must give back the same raw bits (up to 48-bit signals: see below). The same bytes as an
// error frame go through the bus-state decoder.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "tcestd/can/bus_state.hpp"
#include "tcestd/can/signal_codec.hpp"

using namespace tcestd::can;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 6) return 0;
  SignalLayout s;
  s.start_bit = static_cast<std::uint16_t>((data[0] | data[1] << 8) % 512);
  s.length = data[2];
  s.order = (data[3] & 1) ? ByteOrder::kMotorola : ByteOrder::kIntel;
  s.is_signed = (data[3] & 2) != 0;
  s.factor = (data[3] & 4) ? 0.25 : 1.0;
  s.offset = (data[3] & 8) ? -100.0 : 0.0;
  const std::uint8_t len = static_cast<std::uint8_t>(data[4] % (kFdMaxLen + 1));
  // The payload lives in a buffer exactly `len` long, so ASan sees any read past it.
  std::uint8_t* payload = static_cast<std::uint8_t*>(std::malloc(len ? len : 1));
  const std::size_t have = size - 5;
  for (std::size_t i = 0; i < len; ++i) payload[i] = i < have ? data[5 + i] : 0;
  if (layout_error(s, len) == nullptr) {
    const auto v = decode(s, payload, len);
    if (!v || !std::isfinite(*v)) std::abort();
    std::uint8_t* copy = static_cast<std::uint8_t*>(std::malloc(len ? len : 1));
    std::memcpy(copy, payload, len);
    if (!encode(s, copy, len, *v)) std::abort();
    // Exact only while the physical value holds every raw bit: a double carries 53, and the
    // factor and offset cost a few (the fuzzer found a 64-bit signal rounding, as it must).
    if (s.length <= 48 && extract_raw(s, copy) != extract_raw(s, payload)) std::abort();
    std::free(copy);
  }
  std::free(payload);

  Frame f;
  f.kind = FrameKind::kError;
  f.id = (data[0] | data[1] << 8 | std::uint32_t(data[2]) << 16) & kEffMask;
  f.len = static_cast<std::uint8_t>(data[4] % (kClassicMaxLen + 1));
  for (std::size_t i = 0; i < f.len && 5 + i < size; ++i) f.data[i] = data[5 + i];
  BusErrorState st;
  apply_error_frame(f, st);
  if (static_cast<int>(st.state) > 3 || st.error_frames != 1) std::abort();
  return 0;
}
