#pragma once
#include <cstdint>

#include <Random123/philox.h>
#include <Random123/uniform.hpp>

namespace silodem {

/// Independent random streams of the project (one per kind of random choice).
enum class RngStream : std::uint64_t {
  kFillDiameter = 1,
  kFillPosition = 2,
  kInsertionJitter = 3,
};

/// Counter-based generator (Philox 4x64-10): every draw is a pure function of
/// (seed, stream, particle id or event number, step, draw index), never of call order.
class CounterRng {
 public:
  CounterRng(std::uint64_t seed, RngStream stream) : key_{{seed, static_cast<std::uint64_t>(stream)}} {}

  /// Four independent uniform doubles in (0, 1] for counter (subject, step, draw).
  std::array<double, 4> uniform4(std::uint64_t subject, std::uint64_t step,
                                 std::uint64_t draw = 0) const {
    r123::Philox4x64 gen;
    const r123::Philox4x64::ctr_type c{{subject, step, draw, 0}};
    const auto r = gen(c, key_);
    return {r123::u01<double>(r[0]), r123::u01<double>(r[1]), r123::u01<double>(r[2]),
            r123::u01<double>(r[3])};
  }
  /// One uniform double in (0, 1].
  double uniform(std::uint64_t subject, std::uint64_t step = 0, std::uint64_t draw = 0) const {
    return uniform4(subject, step, draw)[0];
  }

 private:
  r123::Philox4x64::key_type key_;
};

}  // namespace silodem
