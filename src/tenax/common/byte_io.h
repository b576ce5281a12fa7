#pragma once
// Little helpers for the versioned binary files (vocabulary, map.tnx): values appended to a byte
// string in the machine's byte order (x86-64 and ARM64 are both little-endian; the files' magic
// and checksum catch a foreign file), read back with bounds checks, and the CRC-32 that guards
// them (zlib's).
//
//   ByteWriter w;  w.Put<std::uint32_t>(7);  w.PutBytes(data, n);
//   ByteReader r(bytes);  std::uint32_t v;  if (!r.Get(&v)) return Error{"truncated"};

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

namespace tenax {

class ByteWriter {
 public:
  template <typename T>
  void Put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    bytes_.append(b, sizeof(T));
  }
  void PutBytes(const void* data, size_t n) { bytes_.append(static_cast<const char*>(data), n); }
  std::string& bytes() { return bytes_; }
  size_t size() const { return bytes_.size(); }

 private:
  std::string bytes_;
};

// Reads [begin, end) of a byte string it does not own (which must outlive it).
class ByteReader {
 public:
  explicit ByteReader(const std::string& bytes, size_t begin = 0, size_t end = std::string::npos)
      : bytes_(bytes), at_(begin), end_(end == std::string::npos ? bytes.size() : end) {}
  // False, and nothing read, when fewer than sizeof(T) bytes remain.
  template <typename T>
  bool Get(T* v) {
    static_assert(std::is_trivially_copyable_v<T>);
    return GetBytes(v, sizeof(T));
  }
  bool GetBytes(void* out, size_t n) {
    if (remaining() < n) return false;
    std::memcpy(out, bytes_.data() + at_, n);
    at_ += n;
    return true;
  }
  size_t offset() const { return at_; }
  size_t remaining() const { return end_ > at_ ? end_ - at_ : 0; }

 private:
  const std::string& bytes_;
  size_t at_, end_;
};

std::uint32_t Crc32(const void* data, size_t n);

}  // namespace tenax
