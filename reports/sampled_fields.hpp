#pragma once
/// Where a JSON block's sampled numbers are, as the block's producer states it next to the
/// function that writes the block (region_sampled_fields beside region_json, ...).
///
/// A sampled number (a simulation, a Monte Carlo count's fraction, ζ's time samples and what
/// rests on them, a search's point) may differ in its last bits on another platform; every other
/// value of a block (exact, interval-certified or optimized by a deterministic algorithm) is
/// reproduced bit for bit.  The review certificate carries every block's statement
/// (/verification/sampled), and `review --verify` compares by it.  Besides these statements,
/// every object whose own "guarantee" begins with "sampled" is sampled as a whole, wherever it
/// is: that guarantee is part of the data.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sjacert {

struct SampledFields {
  bool whole = false;                   ///< every number of the block
  std::vector<std::string> members;     ///< members with these names, at any depth, and all below them
  std::vector<std::string> quantities;  ///< objects whose "quantity" or "name" is one of these

  /// "all", or {"members": [...], "quantities": [...]}.
  nlohmann::json to_json() const;
  /// The inverse of to_json (anything else: nothing sampled).
  static SampledFields from_json(const nlohmann::json& j);
  /// Whether the member `key` with value `value`, inside this block, is sampled as a whole.
  bool marks(const std::string& key, const nlohmann::json& value) const;
};

/// Whether `value` is an object whose own "guarantee" begins with "sampled".
bool states_sampled(const nlohmann::json& value);

}  // namespace sjacert
