// The thin-plate spline's kernel (Turk & O'Brien, "Shape transformation using variational
// implicit functions", SIGGRAPH 1999) on squared distances, in basic IEEE operations only, so
// that loops over it vectorise and every instruction set (isa.h) gives the same bits.
#pragma once

#include <bit>
#include <cstdint>
#include <limits>

namespace blot::blobtree::detail {

// The natural logarithm of x >= DBL_MIN (normal, finite), from basic IEEE operations only, so
// that the loops calling it vectorise and every instruction set (isa.h) gives the same bits:
// x = 2^e m with m in [sqrt(1/2), sqrt(2)), and log m = 2 atanh(s) with s = (m - 1) / (m + 1),
// |s| <= 0.172, summed as its series 2 (s + s^3/3 + ... + s^21/21) (the next term is below
// 1e-17 of the sum). e ln 2 is added in two parts (ln 2 = hi + lo, hi with 32 bits), so e hi
// is exact. Within about 1 ulp of std::log.
inline double logNormal(double x) {
  const std::uint64_t b = std::bit_cast<std::uint64_t>(x);
  double m = std::bit_cast<double>((b & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull);  // in [1, 2)
  // The biased exponent as a double: its bits under 2^52's, less 2^52 (exact).
  double e = std::bit_cast<double>(0x4330000000000000ull | (b >> 52)) - 4503599627370496.0 - 1023.0;
  const bool high = m > 1.4142135623730951;
  m = high ? m * 0.5 : m;
  e = high ? e + 1.0 : e;
  const double s = (m - 1.0) / (m + 1.0), z = s * s;
  double p = 2.0 / 21;
  for (int k = 9; k >= 1; --k) p = p * z + 2.0 / (2 * k + 1);
  constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
  return e * kLn2Hi + ((2.0 * s + s * z * p) + e * kLn2Lo);
}

// Thin-plate kernel on the squared distance d = r^2: phi = r^2 log r = d log(d) / 2 (0 at d = 0,
// its limit; squared distances below DBL_MIN count as 0).
inline double phiSq(double d) {
  const bool live = d >= std::numeric_limits<double>::min();
  const double l = logNormal(live ? d : 1.0);
  return live ? 0.5 * d * l : 0.0;
}

}  // namespace blot::blobtree::detail
