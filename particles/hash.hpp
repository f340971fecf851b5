// FNV-1a 64-bit hash: identifies a case (checkpoints and report folders refuse another case's
// data) and checksums checkpoint headers. Not cryptographic.
#pragma once
#include <cstdint>
#include <string>

namespace granmix {

inline std::uint64_t fnv1a64(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace granmix
