// The hand-written decimal text (decimal_text.hpp) against independent printing: integers
// against printf's %0*llu, fixed-point values against llround(v * 10^d) written one division
// per digit (the rule the golden CSV files hold, docs/outputs.md), over many values.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>

#include "tcestd/can/decimal_text.hpp"

using namespace tcestd::can;

namespace {

std::string reference_uint(std::uint64_t v, int min_digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%0*llu", min_digits, static_cast<unsigned long long>(v));
  return buf;
}

// The CSV's fixed-point rule spelled out plainly: llround, then the integer part and the
// zero-padded fraction, one division per digit.
std::string reference_fixed(double v, int decimals) {
  static constexpr std::int64_t kPow10[] = {1, 10, 100, 1000, 10000, 100000, 1000000};
  auto put_uint = [](std::string& out, std::uint64_t x, int min_digits) {
    char tmp[24];
    int n = 0;
    do {
      tmp[n++] = static_cast<char>('0' + x % 10);
      x /= 10;
    } while (x > 0);
    for (int k = n; k < min_digits; ++k) out += '0';
    while (n > 0) out += tmp[--n];
  };
  std::string out;
  const std::int64_t scaled = std::llround(v * static_cast<double>(kPow10[decimals]));
  if (scaled < 0) out += '-';
  const auto mag = static_cast<std::uint64_t>(scaled < 0 ? -scaled : scaled);
  put_uint(out, mag / static_cast<std::uint64_t>(kPow10[decimals]), 1);
  if (decimals > 0) {
    out += '.';
    put_uint(out, mag % static_cast<std::uint64_t>(kPow10[decimals]), decimals);
  }
  return out;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  return std::string(buf, put_fixed(buf, v, decimals));
}

std::string uint_text(std::uint64_t v, int min_digits) {
  char buf[32];
  return std::string(buf, put_uint(buf, v, min_digits));
}

}  // namespace

TEST_CASE("put_uint writes what printf's %0*llu writes", "[decimal]") {
  std::mt19937_64 rng(1);
  for (int w : {1, 6, 10}) {
    for (std::uint64_t v : {0ull, 9ull, 10ull, 99ull, 100ull, 999999ull, 1000000ull, 9999999999ull,
                            10000000000ull, 18446744073709551615ull})
      CHECK(uint_text(v, w) == reference_uint(v, w));
    for (int k = 0; k < 200000; ++k) {
      // Every digit count: a random value shifted down to a random width.
      const std::uint64_t v = rng() >> (rng() % 64);
      REQUIRE(uint_text(v, w) == reference_uint(v, w));
    }
  }
}

TEST_CASE("round_half_away is llround wherever the CSV uses it", "[decimal]") {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> frac(-1.0, 1.0);
  for (double x :
       {0.0, -0.0, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5, 0.49999999999999994, -0.49999999999999994,
        4503599627370495.5, -4503599627370495.5, 4503599627370497.0, 1e18, -1e18})
    CHECK(round_half_away(x) == std::llround(x));
  for (int k = 0; k < 1000000; ++k) {
    // Halves exactly, and values one ulp either side of them, at every magnitude up to 1e18.
    const double base = std::floor(std::ldexp(frac(rng), static_cast<int>(rng() % 60)));
    const double half = base + 0.5;
    for (double x : {half, std::nextafter(half, 0.0), std::nextafter(half, 1e300),
                     std::ldexp(frac(rng), static_cast<int>(rng() % 60))})
      REQUIRE(round_half_away(x) == std::llround(x));
  }
}

TEST_CASE("put_fixed prints every value as the CSV printed it", "[decimal]") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int d = 0; d <= kMaxDecimals; ++d) {
    for (double v : {0.0, -0.0, 0.5, -0.5, 0.05, -0.05, 1e-7, -1e-7, 0.125, 2.675, 1.005,
                     999999999999.0, -999999999999.0, 0.00049999999999999999})
      CHECK(fixed(v, d) == reference_fixed(v, d));
    for (int k = 0; k < 300000; ++k) {
      // Magnitudes from 1e-8 to 1e12, and values on the rounding boundary of the last digit.
      const double v = unit(rng) * std::pow(10.0, static_cast<double>(rng() % 21) - 8.0);
      REQUIRE(fixed(v, d) == reference_fixed(v, d));
      const double boundary = (std::round(v * std::pow(10.0, d)) + 0.5) / std::pow(10.0, d);
      if (std::fabs(boundary) < 1e12) REQUIRE(fixed(boundary, d) == reference_fixed(boundary, d));
    }
  }
}
