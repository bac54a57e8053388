#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace silodem {

/// An observer whose state goes into checkpoints, so a resumed run continues it exactly.
class Stateful {
 public:
  virtual ~Stateful() = default;
  /// Unique name of the state in the checkpoint's /extra groups.
  virtual std::string state_name() const = 0;
  virtual void save_state(std::vector<double>& f64, std::vector<std::int64_t>& i64) const = 0;
  virtual void load_state(const std::vector<double>& f64, const std::vector<std::int64_t>& i64) = 0;
};

}  // namespace silodem
