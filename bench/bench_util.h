// Small helpers shared by the benchmark tools.
#pragma once
#include <cstddef>
#include <cstdint>

namespace meshrig::bench {

// FNV-1a over n bytes, continuing from h (start with 14695981039346656037): an output hash
// that shows whether a speed lever kept the result.
inline std::uint64_t fnv(std::uint64_t h, const void* p, std::size_t n) {
  const unsigned char* b = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

}  // namespace meshrig::bench
