#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <xxhash.h>

namespace silodem {

/// Streams bytes into an XXH3-64 state.
class Xxh3Stream {
 public:
  Xxh3Stream() : st_(XXH3_createState()) { XXH3_64bits_reset(st_); }
  ~Xxh3Stream() { XXH3_freeState(st_); }
  Xxh3Stream(const Xxh3Stream&) = delete;
  Xxh3Stream& operator=(const Xxh3Stream&) = delete;
  void bytes(const void* p, std::size_t n) {
    if (n) XXH3_64bits_update(st_, p, n);
  }
  template <class T>
  void value(const T& v) {
    bytes(&v, sizeof(T));
  }
  template <class T, class Alloc>
  void array(const std::vector<T, Alloc>& v) {
    value(static_cast<std::uint64_t>(v.size()));
    bytes(v.data(), v.size() * sizeof(T));
  }
  void text(const std::string& s) {
    value(static_cast<std::uint64_t>(s.size()));
    bytes(s.data(), s.size());
  }
  std::uint64_t digest() const { return XXH3_64bits_digest(st_); }

 private:
  XXH3_state_t* st_;
};

}  // namespace silodem
