#include "reports/sampled_fields.hpp"

#include <algorithm>

namespace sjacert {

namespace {
bool listed(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}
}  // namespace

nlohmann::json SampledFields::to_json() const {
  if (whole) return "all";
  return {{"members", members}, {"quantities", quantities}};
}

SampledFields SampledFields::from_json(const nlohmann::json& j) {
  SampledFields f;
  if (j.is_string()) {
    f.whole = j.get<std::string>() == "all";
    return f;
  }
  if (!j.is_object()) return f;
  for (const char* part : {"members", "quantities"}) {
    const auto it = j.find(part);
    if (it == j.end() || !it->is_array()) continue;
    std::vector<std::string>& into = std::string(part) == "members" ? f.members : f.quantities;
    for (const auto& name : *it)
      if (name.is_string()) into.push_back(name.get<std::string>());
  }
  return f;
}

bool SampledFields::marks(const std::string& key, const nlohmann::json& value) const {
  if (whole || listed(members, key)) return true;
  if (!value.is_object()) return false;
  for (const char* k : {"quantity", "name"}) {
    const auto q = value.find(k);
    if (q != value.end() && q->is_string() && listed(quantities, q->get<std::string>())) return true;
  }
  return false;
}

bool states_sampled(const nlohmann::json& value) {
  if (!value.is_object()) return false;
  const auto g = value.find("guarantee");
  return g != value.end() && g->is_string() && g->get<std::string>().rfind("sampled", 0) == 0;
}

}  // namespace sjacert
