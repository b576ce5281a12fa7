#include "tenax/common/byte_io.h"

#include <algorithm>

#include <zlib.h>

namespace tenax {

std::uint32_t Crc32(const void* data, size_t n) {
  // zlib takes the length as uInt: feed it in chunks for buffers beyond 4 GiB.
  uLong crc = crc32(0L, Z_NULL, 0);
  const auto* p = static_cast<const Bytef*>(data);
  while (n > 0) {
    const uInt chunk = static_cast<uInt>(std::min<size_t>(n, 1u << 30));
    crc = crc32(crc, p, chunk);
    p += chunk;
    n -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

}  // namespace tenax
