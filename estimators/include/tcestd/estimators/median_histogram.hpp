// A streaming median in fixed memory whose range comes from the data: N bins that start
// `initial_width` wide around the first sample and double their width (merging pairs) each
// time a sample falls outside, so any range is covered with no allocation and no range given
// in advance. The median is exact to one bin: initial_width while the samples span less than
// N * initial_width, and span / (N / 2) at most after that.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace tcestd::est {

template <std::size_t N>
class MedianHistogram {
  static_assert(N >= 4 && N % 2 == 0, "an even number of bins");

 public:
  explicit MedianHistogram(double initial_width) : initial_width_(initial_width) {}

  void add(double x) {
    if (!std::isfinite(x)) return;
    if (count_ == 0) {
      width_ = initial_width_;
      lo_ = x - width_ * double(N / 2);
    }
    // Each doubling at least doubles the covered span: a finite sample is reached in at most
    // about 2100 doublings (the exponent range of double), and in a handful in practice.
    while (x < lo_) grow_down();
    while (x >= lo_ + width_ * double(N)) grow_up();
    auto i = static_cast<std::size_t>((x - lo_) / width_);
    if (i >= N) i = N - 1;
    ++bins_[i];
    ++count_;
  }

  std::uint64_t count() const { return count_; }
  double bin_width() const { return width_; }

  /// The centre of the bin holding the median sample; NaN without samples.
  double median() const {
    if (count_ == 0) return std::nan("");
    std::uint64_t below = 0;
    for (std::size_t i = 0; i < N; ++i) {
      below += bins_[i];
      if (2 * below >= count_) return lo_ + (double(i) + 0.5) * width_;
    }
    return lo_ + (double(N) - 0.5) * width_;
  }

  void reset() {
    bins_.fill(0);
    count_ = 0;
  }

 private:
  // Twice the width, the old range the lower half: bins 2i and 2i + 1 become bin i.
  void grow_up() {
    for (std::size_t i = 0; i < N / 2; ++i) bins_[i] = bins_[2 * i] + bins_[2 * i + 1];
    for (std::size_t i = N / 2; i < N; ++i) bins_[i] = 0;
    width_ *= 2.0;
  }
  // Twice the width, the old range the upper half.
  void grow_down() {
    for (std::size_t i = N; i-- > N / 2;) {
      const std::size_t j = 2 * (i - N / 2);
      bins_[i] = bins_[j] + bins_[j + 1];
    }
    for (std::size_t i = 0; i < N / 2; ++i) bins_[i] = 0;
    lo_ -= width_ * double(N);
    width_ *= 2.0;
  }

  double initial_width_;
  double width_ = 0.0;
  double lo_ = 0.0;
  std::uint64_t count_ = 0;
  std::array<std::uint32_t, N> bins_{};
};

}  // namespace tcestd::est
