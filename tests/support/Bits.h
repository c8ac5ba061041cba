#pragma once
// The bit pattern of a double: tests that say "bit for bit" compare these, not values
// (0.0 and -0.0, or two NaNs, would compare otherwise).
#include <cstdint>
#include <cstring>

namespace crawlsim {

inline std::uint64_t bits(double d) {
  std::uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}

}  // namespace crawlsim
