#pragma once
// FNV-1a 64-bit hash of raw bytes: a state fingerprint for determinism tests
// (Box2D's test_determinism). Not cryptographic.
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

namespace drilos {

class Hasher {
 public:
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h_ ^= p[i];
      h_ *= 1099511628211ull;
    }
  }
  template <class T>
    requires std::is_trivially_copyable_v<T>
  void add(std::span<const T> v) { bytes(v.data(), v.size_bytes()); }
  template <class T>
    requires std::is_trivially_copyable_v<T>
  void value(const T& v) { bytes(&v, sizeof(T)); }
  std::uint64_t digest() const { return h_; }

 private:
  std::uint64_t h_ = 14695981039346656037ull;
};

}  // namespace drilos
