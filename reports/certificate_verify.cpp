// Reading a review certificate back and comparing it with a recomputed one
// (reports/certificate.hpp: read_certificate_input, field_rule, verify_certificate).
#include "reports/certificate.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>

#include "model/enum_names.hpp"
#include "model/input_error.hpp"
#include "model/sha256.hpp"
#include "model/validation.hpp"
#include "reports/sampled_fields.hpp"

namespace sjacert {

namespace {

using nlohmann::json;

/// Where the certificate carries its blocks' statements of their sampled numbers.
constexpr const char* kSampledFieldsPointer = "/verification/sampled";

// --- comparison ---------------------------------------------------------------------------

std::string shorten(const json& v) {
  std::string s = v.dump();
  if (s.size() > 120) s = s.substr(0, 117) + "...";
  return s;
}

std::string escape_pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

/// The keys of two objects, each once, in order.
std::set<std::string> union_keys(const json& a, const json& b) {
  std::set<std::string> keys;
  for (auto it = a.begin(); it != a.end(); ++it) keys.insert(it.key());
  for (auto it = b.begin(); it != b.end(); ++it) keys.insert(it.key());
  return keys;
}

struct Comparer {
  const VerificationOptions& options;
  VerificationResult& result;
  /// The blocks' statements of their sampled numbers (/verification/sampled of the recomputed
  /// certificate: this build's producers), by JSON pointer.
  std::map<std::string, SampledFields> blocks;

  void differ(const std::string& pointer, FieldRule rule, const json* a, const json* b) {
    result.differences.push_back({pointer, rule, a ? shorten(*a) : "(missing)", b ? shorten(*b) : "(missing)"});
  }

  /// /environment: the values are the machine's, but the fields and their types are the
  /// certificate's.
  void same_shape(const std::string& pointer, const json& a, const json& b) {
    if (a.is_object() && b.is_object()) {
      for (const std::string& k : union_keys(a, b)) {
        const std::string child = pointer + "/" + escape_pointer_token(k);
        const auto ia = a.find(k), ib = b.find(k);
        if (ia == a.end() || ib == b.end())
          differ(child, FieldRule::Reported, ia == a.end() ? nullptr : &*ia, ib == b.end() ? nullptr : &*ib);
        else same_shape(child, *ia, *ib);
      }
      return;
    }
    if (a.is_array() && b.is_array()) {
      // Lengths may differ (argv); each entry has the type of the recomputed ones.
      if (b.empty() && !a.empty()) return differ(pointer, FieldRule::Reported, &a, &b);
      for (std::size_t i = 0; i < a.size(); ++i) same_shape(pointer + "/" + std::to_string(i), a[i], b[std::min(i, b.size() - 1)]);
      return;
    }
    ++result.reported_fields;
    const bool same_kind = (a.is_number() && b.is_number()) || (a.is_string() && b.is_string()) ||
                           (a.is_boolean() && b.is_boolean()) || (a.is_null() && b.is_null());
    if (!same_kind) differ(pointer, FieldRule::Reported, &a, &b);
  }

  /// `block`: the statement of the innermost block around `pointer` (nullptr outside blocks).
  void walk(const std::string& pointer, const json& a, const json& b, bool sampled, const SampledFields* block) {
    if (pointer == "/environment") return same_shape(pointer, a, b);
    if (a.is_object() && b.is_object()) {
      for (const std::string& k : union_keys(a, b)) {
        const std::string child = pointer + "/" + escape_pointer_token(k);
        const auto ia = a.find(k), ib = b.find(k);
        // A certificate written before the blocks stated their sampled numbers lacks them.
        if (child == kSampledFieldsPointer && ia == a.end()) continue;
        if (ia == a.end() || ib == b.end()) {
          differ(child, FieldRule::Exact, ia == a.end() ? nullptr : &*ia, ib == b.end() ? nullptr : &*ib);
          continue;
        }
        const auto own = blocks.find(child);
        const SampledFields* inner = own != blocks.end() ? &own->second : block;
        walk(child, *ia, *ib,
             sampled || states_sampled(*ia) || (block && block->marks(k, *ia)) || (inner && inner != block && inner->whole),
             inner);
      }
      return;
    }
    if (a.is_array() && b.is_array()) {
      if (a.size() != b.size()) {
        differ(pointer, FieldRule::Exact, &a, &b);
        return;
      }
      for (std::size_t i = 0; i < a.size(); ++i)
        walk(pointer + "/" + std::to_string(i), a[i], b[i],
             sampled || states_sampled(a[i]) || (block && block->marks("", a[i])), block);
      return;
    }
    const FieldRule rule = field_rule(pointer, sampled, a);
    if (rule == FieldRule::Tolerance) {
      ++result.tolerance_fields;
      if (!b.is_number()) return differ(pointer, rule, &a, &b);
      const double x = a.get<double>(), y = b.get<double>();
      if (!(x == y || std::abs(x - y) <= options.relative_tolerance * std::max(std::abs(x), std::abs(y))))
        differ(pointer, rule, &a, &b);
      return;
    }
    ++result.exact_fields;
    bool same = a.type() == b.type() && a == b;
    // JSON numbers parse to the same double they were written from (shortest round trip);
    // compare them as doubles so that 1 and 1.0 written by the same program agree.
    if (!same && a.is_number() && b.is_number()) same = a.get<double>() == b.get<double>();
    if (!same) differ(pointer, rule, &a, &b);
  }
};

}  // namespace

namespace {
[[noreturn]] void bad_certificate(const std::string& source, const std::string& key, const std::string& what) {
  throw InputError(source + ": " + key, what);
}
}  // namespace

namespace {
/// A certificate nests about ten levels; the comparison walks it recursively, so a document
/// nested deeper than this is refused rather than walked.
constexpr int kMaxCertificateDepth = 64;

/// Whether `j` nests more than `limit` levels deep (it looks no deeper than that).
bool deeper_than(const json& j, int limit) {
  if (!j.is_structured()) return false;
  if (limit == 0) return true;
  for (const json& v : j)
    if (deeper_than(v, limit - 1)) return true;
  return false;
}
}  // namespace

CertificateInput read_certificate_input(const json& c, const std::string& source) {
  if (!c.is_object()) bad_certificate(source, "(document)", "not a JSON object");
  if (deeper_than(c, kMaxCertificateDepth))
    bad_certificate(source, "(document)", fmt::format("nested more than {} levels deep (not a certificate)",
                                                      kMaxCertificateDepth));
  if (!c.contains("format") || !c["format"].is_string() || c["format"].get<std::string>() != kCertificateFormat)
    bad_certificate(source, "format", fmt::format("expected \"{}\" (not a review certificate)", kCertificateFormat));
  if (!c.contains("format_version") || !c["format_version"].is_number_integer() ||
      c["format_version"].get<int>() != kCertificateFormatVersion)
    bad_certificate(source, "format_version", fmt::format("this sjacert reads version {}", kCertificateFormatVersion));
  CertificateInput in;
  const json* scenario = c.contains("scenario") && c["scenario"].is_object() ? &c["scenario"] : nullptr;
  if (!scenario || !scenario->contains("toml") || !(*scenario)["toml"].is_string())
    bad_certificate(source, "scenario.toml", "missing (the embedded scenario)");
  in.toml = (*scenario)["toml"].get<std::string>();
  if (scenario->contains("sha256") && (*scenario)["sha256"].is_string()) in.recorded_sha256 = (*scenario)["sha256"];
  if (scenario->contains("source") && (*scenario)["source"].is_string()) in.source = (*scenario)["source"];
  const json* review = c.contains("review") && c["review"].is_object() ? &c["review"] : nullptr;
  if (!review || !review->contains("depth") || !(*review)["depth"].is_string())
    bad_certificate(source, "review.depth", "missing");
  const auto depth = enum_from_string<ReviewDepth>((*review)["depth"].get<std::string>());
  if (!depth) bad_certificate(source, "review.depth", fmt::format("unknown value (expected {})", enum_choices<ReviewDepth>()));
  in.depth = *depth;
  if (review->contains("skipped")) {
    const json& skipped = (*review)["skipped"];
    if (!skipped.is_array()) bad_certificate(source, "review.skipped", "not an array of stage names");
    for (const json& name : skipped) {
      const auto stage = name.is_string() ? enum_from_string<ReviewStage>(name.get<std::string>()) : std::nullopt;
      if (!stage)
        bad_certificate(source, "review.skipped",
                        fmt::format("{} is not a stage (expected {})", name.dump(), enum_choices<ReviewStage>()));
      in.skipped.insert(*stage);
    }
  }
  if (c.contains("reproduction") && c["reproduction"].is_object() && c["reproduction"].contains("sjacert_version") &&
      c["reproduction"]["sjacert_version"].is_string())
    in.sjacert_version = c["reproduction"]["sjacert_version"];
  return in;
}

FieldRule field_rule(const std::string& pointer, bool in_sampled_context, const json& value) {
  if (pointer == "/environment" || pointer.rfind("/environment/", 0) == 0) return FieldRule::Reported;
  if (in_sampled_context && value.is_number_float()) return FieldRule::Tolerance;
  return FieldRule::Exact;
}

void VerificationOptions::validate() const {
  require_non_negative("", "relative_tolerance", relative_tolerance);
  require_finite("", "relative_tolerance", relative_tolerance);
}

VerificationResult verify_certificate(const json& recorded, const json& recomputed, const VerificationOptions& options) {
  options.validate();
  VerificationResult result;
  // The recorded scenario must be the one its SHA-256 names: an edited scenario is a difference
  // even when the edit happens to leave every result unchanged.
  const json* scenario = recorded.contains("scenario") ? &recorded["scenario"] : nullptr;
  if (scenario && scenario->contains("toml") && (*scenario)["toml"].is_string()) {
    const std::string actual = sha256_hex((*scenario)["toml"].get<std::string>());
    const std::string stated = scenario->contains("sha256") && (*scenario)["sha256"].is_string()
                                   ? (*scenario)["sha256"].get<std::string>()
                                   : std::string();
    if (actual != stated)
      result.differences.push_back({"/scenario/sha256", FieldRule::Exact, json(stated).dump(),
                                    json(actual).dump() + " (the SHA-256 of the embedded scenario text)"});
  }
  Comparer comparer{options, result, {}};
  const json::json_pointer at(kSampledFieldsPointer);
  if (recomputed.contains(at) && recomputed.at(at).is_object())
    for (const auto& [pointer, fields] : recomputed.at(at).items()) comparer.blocks[pointer] = SampledFields::from_json(fields);
  comparer.walk("", recorded, recomputed, false, nullptr);
  // One entry per field (the SHA-256 check and the walk may both name /scenario/sha256).
  std::set<std::string> seen;
  std::erase_if(result.differences, [&](const FieldDifference& d) { return !seen.insert(d.field).second; });
  result.status = result.differences.empty() ? VerificationStatus::Reproduced : VerificationStatus::Differs;
  result.message =
      result.differences.empty()
          ? fmt::format("reproduced: {} fields bit for bit, {} within relative {:g}, {} reported, not compared "
                        "(environment)",
                        result.exact_fields, result.tolerance_fields, options.relative_tolerance, result.reported_fields)
          : fmt::format("{} field(s) differ ({} compared bit for bit, {} within relative {:g}, {} reported, not "
                        "compared)",
                        result.differences.size(), result.exact_fields, result.tolerance_fields,
                        options.relative_tolerance, result.reported_fields);
  return result;
}

}  // namespace sjacert