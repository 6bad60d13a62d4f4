// Decimal text of the numbers tcestd writes (candump log timestamps, CSV rows): integers
// with a minimum width, and fixed-point values rounded half away from zero. Written by hand
// rather than with printf, fmt or std::to_chars: it runs for every column of every tick, and
// its rounding is the one the CSV files hold, llround(v * 10^decimals), which is not the
// correctly rounded decimal of the binary value that std::to_chars(fixed, precision) gives
// (exact halves, and products rounded up to a half, differ: docs/outputs.md, "CSV columns").
// No locale, nothing allocated; tests/can/test_decimal_text.cpp holds it against llround
// and printf over many values.
#pragma once

#include <cstdint>
#include <cstring>

namespace tcestd::can {

namespace decimal_detail {
inline constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";
inline constexpr double kPow10[] = {1.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6};
}  // namespace decimal_detail

/// Largest `decimals` put_fixed accepts.
inline constexpr int kMaxDecimals = 6;

/// Decimal digits of v, zero-padded on the left to at least `min_digits` (at most 20).
/// Returns the end of the text.
inline char* put_uint(char* p, std::uint64_t v, int min_digits) {
  int n = 1;
  for (std::uint64_t t = 10; n < 20 && v >= t; t *= 10) ++n;
  char* const end = p + (n > min_digits ? n : min_digits);
  char* q = end;
  while (v >= 100) {
    q -= 2;
    std::memcpy(q, decimal_detail::kDigitPairs + 2 * (v % 100), 2);
    v /= 100;
  }
  if (v >= 10) {
    q -= 2;
    std::memcpy(q, decimal_detail::kDigitPairs + 2 * v, 2);
  } else {
    *--q = static_cast<char>('0' + v);
  }
  while (q > p) *--q = '0';
  return end;
}

/// llround(x) for |x| < 2^62: half away from zero. The truncation of such an x is exact, and
/// so is x minus it (Sterbenz), so the comparison with one half decides exactly as llround.
inline std::int64_t round_half_away(double x) {
  auto t = static_cast<std::int64_t>(x);
  const double f = x - static_cast<double>(t);
  if (f >= 0.5)
    ++t;
  else if (f <= -0.5)
    --t;
  return t;
}

/// v with `decimals` (0..kMaxDecimals) fraction digits: llround(v * 10^decimals) written
/// as sign, integer part, '.', fraction. Precondition: v finite and |v| < 1e12.
inline char* put_fixed(char* p, double v, int decimals) {
  const std::int64_t scaled = round_half_away(v * decimal_detail::kPow10[decimals]);
  if (scaled < 0) *p++ = '-';
  const auto mag = static_cast<std::uint64_t>(scaled < 0 ? -scaled : scaled);
  // The digits of mag / 10^d, then '.', then mag % 10^d padded to d digits: mag's digits
  // padded to d + 1, with the point put in before the last d.
  char* const end = put_uint(p, mag, decimals + 1);
  if (decimals == 0) return end;
  std::memmove(end - decimals + 1, end - decimals, static_cast<std::size_t>(decimals));
  end[-decimals] = '.';
  return end + 1;
}

}  // namespace tcestd::can
