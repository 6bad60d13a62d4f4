// The rounding the replay identity of amd64 and arm64 relies on (docs/building.md, "Floating
// point"): with -ffp-contract=off, a*b + c rounds the product and then the sum, where a fused
// multiply-add (GCC's default on aarch64) rounds once.
#include <catch2/catch.hpp>

#include <cmath>

TEST_CASE("a*b + c rounds the product before adding c", "[fp]") {
  // Read through volatile so that the compiler cannot fold the expressions at compile time.
  volatile double va = 1.0 + 0x1p-30;
  volatile double vb = 1.0 - 0x1p-30;
  volatile double vc = -1.0;
  const double a = va;
  const double b = vb;
  const double c = vc;
  // a*b = 1 - 2^-60 exactly; rounded to a double it is 1, so the sum is 0. Fused, the exact
  // product meets c and the result is -2^-60.
  CHECK(std::fma(a, b, c) == -0x1p-60);
  CHECK(a * b + c == 0.0);
}
