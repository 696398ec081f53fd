#include "reports/shard_file.hpp"

#include <algorithm>
#include <array>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "reports/json_util.hpp"
#include "model/sha256.hpp"
#include "reports/version.hpp"
#include "solvers/byte_codec.hpp"

namespace sjacert {

namespace {

using nlohmann::json;

constexpr std::string_view kFormat = "sjacert-montecarlo-shard";
/// 2: each case carries its step stability; 3: the identity also covers the shard count and the
/// file's version; 4: each case carries the shares of the physical limits it used.
constexpr int kFormatVersion = 4;
constexpr std::string_view kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

}  // namespace

std::string base64_encode(std::string_view in) {
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < in.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, in.size() - i);
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 3; ++k) v = (v << 8) | (k < n ? static_cast<unsigned char>(in[i + k]) : 0u);
    for (std::size_t k = 0; k < 4; ++k) out += k <= n ? kAlphabet[(v >> (18 - 6 * k)) & 63u] : '=';
  }
  return out;
}

std::optional<std::string> base64_decode(std::string_view in) {
  if (in.size() % 4) return std::nullopt;
  std::array<int, 256> value;
  value.fill(-1);
  for (std::size_t k = 0; k < kAlphabet.size(); ++k) value[static_cast<unsigned char>(kAlphabet[k])] = static_cast<int>(k);
  std::string out;
  out.reserve(in.size() / 4 * 3);
  for (std::size_t i = 0; i < in.size(); i += 4) {
    std::uint32_t v = 0;
    int pad = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const char c = in[i + k];
      if (c == '=' && i + 4 == in.size() && k >= 2) {
        ++pad;
        v <<= 6;
        continue;
      }
      if (pad || value[static_cast<unsigned char>(c)] < 0) return std::nullopt;
      v = (v << 6) | static_cast<std::uint32_t>(value[static_cast<unsigned char>(c)]);
    }
    for (int k = 0; k < 3 - pad; ++k) out += static_cast<char>((v >> (16 - 8 * k)) & 255u);
  }
  return out;
}

namespace {

/// What every shard of one split of one study shares: its identity is the SHA-256 of these
/// bytes (see the header).
std::string identity_bytes(std::string_view version, std::string_view commit, const std::string& toml,
                           const std::string& study, std::int64_t shard_count) {
  ByteWriter w;
  w.put_string(kFormat);
  w.put_i64(kFormatVersion);
  w.put_string(version);
  w.put_string(commit);
  w.put_string(toml);
  w.put_string(study);
  w.put_i64(shard_count);
  return w.take();
}

json bounds(const RelativeBounds& b) { return {{"minus", to_json(b.minus)}, {"plus", to_json(b.plus)}}; }

bool same_bounds(const RelativeBounds& a, const RelativeBounds& b) { return a.minus == b.minus && a.plus == b.plus; }

/// The configuration the study of `r` ran: `c` with the study's run settings and box.
Configuration study_configuration(const Configuration& c, const MonteCarloResult& r) {
  Configuration out = c;
  out.run.simulation = r.simulation;
  out.run.montecarlo.cases = r.study_cases;
  out.run.montecarlo.seed = r.seed;
  out.run.montecarlo.criterion = r.criterion;
  Uncertainty& u = out.scenario.uncertainty;
  if (!same_bounds(u.theta1, r.box.theta1) || !same_bounds(u.theta2, r.box.theta2)) {
    u.theta1 = r.box.theta1;
    u.theta2 = r.box.theta2;
    u.source = "the box the Monte Carlo study of this shard drew from (not the configured one)";
  }
  return out;
}

/// The study settings (no cases) a configuration gives.
MonteCarloResult study_of(const Configuration& c) {
  MonteCarloResult r;
  r.study_cases = c.run.montecarlo.cases;
  r.seed = c.run.montecarlo.seed;
  r.box = scenario_deviation_box(c.scenario);
  r.criterion = c.run.montecarlo.criterion;
  r.simulation = c.run.simulation;
  return r;
}

/// The first field in which two study settings differ, as "name a instead of b" (empty when
/// they agree bit for bit).
std::string study_difference(const MonteCarloResult& a, const MonteCarloResult& b) {
  if (a.study_cases != b.study_cases) return fmt::format("{} cases instead of {}", a.study_cases, b.study_cases);
  if (a.seed != b.seed) return fmt::format("seed {} instead of {}", a.seed, b.seed);
  if (!same_bounds(a.box.theta1, b.box.theta1) || !same_bounds(a.box.theta2, b.box.theta2))
    return "another deviation box";
  if (a.criterion.tail_fraction != b.criterion.tail_fraction || a.criterion.tolerance != b.criterion.tolerance)
    return "another convergence criterion";
  if (encode_study(a) != encode_study(b)) {
    const SimulationSettings &x = a.simulation, &y = b.simulation;
    if (x.horizon != y.horizon) return fmt::format("horizon {} instead of {}", x.horizon, y.horizon);
    if (x.step != y.step) return fmt::format("step {} instead of {}", x.step, y.step);
    return "other integration settings";
  }
  return {};
}

/// The shard document of what it holds (the writer, and what a reader checks a file against).
json shard_json(std::string_view version, std::string_view commit, const std::string& scenario_name,
                const std::string& toml, const std::string& study, const std::string& cases, const MonteCarloResult& r,
                ShardSpec spec) {
  const CaseRange range = shard_cases(r.study_cases, spec.index, spec.count);
  return {{"format", kFormat},
          {"format_version", kFormatVersion},
          {"sjacert", {{"version", version}, {"commit", commit}}},
          {"study",
           {{"identity_sha256", sha256_hex(identity_bytes(version, commit, toml, study, spec.count))},
            {"scenario", scenario_name},
            {"configuration_sha256", sha256_hex(toml)},
            {"cases", r.study_cases},
            {"seed", r.seed},
            {"theta1_deviation", bounds(r.box.theta1)},
            {"theta2_deviation", bounds(r.box.theta2)},
            {"horizon", r.simulation.horizon},
            {"step", r.simulation.step},
            {"integrator", r.simulation.integrator},
            {"configuration", toml},
            {"settings", base64_encode(study)}}},
          {"shard",
           {{"index", spec.index},
            {"count", spec.count},
            {"first_case", range.first},
            {"cases", range.count},
            {"converged", r.converged},
            {"diverged", r.diverged}}},
          {"payload", {{"encoding", "base64"}, {"sha256", sha256_hex(cases)}, {"cases", base64_encode(cases)}}}};
}

/// "study.seed" for the JSON pointer "/study/seed".
std::string dotted(const std::string& pointer) {
  std::string out;
  for (char ch : pointer.substr(pointer.empty() ? 0 : 1)) out += ch == '/' ? '.' : ch;
  return out;
}

/// A value for a message: a number or string as written (cut at 80 characters), a structure
/// by its kind (it may be nested arbitrarily deep).
std::string shortened(const json& v) {
  if (v.is_object()) return "an object";
  if (v.is_array()) return "an array";
  std::string text = v.dump();
  return text.size() > 80 ? text.substr(0, 77) + "..." : text;
}

}  // namespace

std::string shard_file_text(const Configuration& c, const MonteCarloResult& r, ShardSpec spec) {
  const Configuration study_config = study_configuration(c, r);
  const std::string toml = configuration_to_toml(study_config);
  const std::string study = encode_study(r);
  // A shard holds summaries: the time series, if the study recorded them, stay out.
  const bool series = std::any_of(r.cases.begin(), r.cases.end(),
                                  [](const MonteCarloCase& k) { return k.simulation.series.samples() > 0; });
  std::string cases;
  if (series) {
    std::vector<MonteCarloCase> summaries = r.cases;
    for (MonteCarloCase& k : summaries) k.simulation.series = TimeSeries{};
    cases = encode_cases(summaries);
  } else {
    cases = encode_cases(r.cases);
  }
  return shard_json(kVersion, kGitCommit, study_config.scenario.name, toml, study, cases, r, spec).dump(1) + "\n";
}

ShardFile parse_shard_file(const std::string& text, const std::string& path) {
  auto bad = [&](const std::string& key, const std::string& what) -> InputError {
    return InputError(key.empty() ? path : path + ": " + key, what);
  };
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw bad("", "not a shard file (not a JSON object)");
  if (!j.contains("format") || j["format"] != kFormat) throw bad("format", fmt::format("not a shard file (expected \"{}\")", kFormat));
  if (!j.contains("format_version") || j["format_version"] != kFormatVersion)
    throw bad("format_version", fmt::format("unsupported shard format (this sjacert reads version {})", kFormatVersion));
  auto field = [&](const char* section, const char* key) -> const json& {
    if (!j.contains(section) || !j[section].is_object() || !j[section].contains(key))
      throw bad(fmt::format("{}.{}", section, key), "missing");
    return j[section][key];
  };
  auto text_of = [&](const char* section, const char* key) {
    const json& v = field(section, key);
    if (!v.is_string()) throw bad(fmt::format("{}.{}", section, key), "must be a string");
    return v.get<std::string>();
  };
  auto integer_of = [&](const char* section, const char* key) {
    const json& v = field(section, key);
    if (!v.is_number_integer()) throw bad(fmt::format("{}.{}", section, key), "must be an integer");
    return v.get<std::int64_t>();
  };
  auto decoded = [&](const char* section, const char* key) {
    const auto bytes = base64_decode(text_of(section, key));
    if (!bytes) throw bad(fmt::format("{}.{}", section, key), "is not base64");
    return *bytes;
  };

  ShardFile f;
  f.path = path;
  const std::string version = text_of("sjacert", "version"), commit = text_of("sjacert", "commit");
  f.configuration = text_of("study", "configuration");
  const std::string study = decoded("study", "settings");
  f.spec = {integer_of("shard", "index"), integer_of("shard", "count")};
  f.identity = sha256_hex(identity_bytes(version, commit, f.configuration, study, f.spec.count));
  if (text_of("study", "identity_sha256") != f.identity)
    throw bad("study.identity_sha256", "does not match the study it describes (the file was edited or damaged)");
  if (version != kVersion || commit != kGitCommit)
    throw bad("sjacert", fmt::format("written by sjacert {} (commit {}), this is {} (commit {}): merge the shards with "
                                     "the build that wrote them",
                                     version, commit, kVersion, kGitCommit));
  if (f.spec.count < 1 || f.spec.index < 0 || f.spec.index >= f.spec.count)
    throw bad("shard", fmt::format("{}/{} is not a shard (0 <= K < S)", f.spec.index, f.spec.count));
  MonteCarloResult header;
  try {
    header = decode_study(study);
  } catch (const ByteCodecError& e) {
    throw bad("study.settings", std::string("malformed: ") + e.what());
  }
  // The study the configuration gives: the settings must be those, bit for bit.
  f.study = parse_configuration(f.configuration, path + " (study.configuration)");
  if (const std::string d = study_difference(header, study_of(f.study)); !d.empty())
    throw bad("study.settings", fmt::format("not the study its configuration gives ({})", d));
  const std::string cases = decoded("payload", "cases");
  if (sha256_hex(cases) != text_of("payload", "sha256"))
    throw bad("payload.sha256", "does not match the cases (the file was edited or damaged)");
  try {
    f.result = header;
    f.result.cases = decode_cases(cases, header.simulation);
  } catch (const ByteCodecError& e) {
    throw bad("payload", std::string("malformed: ") + e.what());
  }
  const CaseRange range = shard_cases(f.result.study_cases, f.spec.index, f.spec.count);
  bool in_order = static_cast<std::int64_t>(f.result.cases.size()) == range.count;
  for (std::size_t i = 0; in_order && i < f.result.cases.size(); ++i)
    in_order = f.result.cases[i].index == range.first + static_cast<std::int64_t>(i);
  if (!in_order)
    throw bad("payload", fmt::format("does not hold cases {}..{} of shard {}/{}", range.first,
                                     range.first + range.count - 1, f.spec.index, f.spec.count));
  for (const MonteCarloCase& c : f.result.cases)
    if (const auto defect = case_inconsistency(f.study.scenario, f.result, c))
      throw bad(fmt::format("payload: case {}", c.index), *defect);
  tally_cases(f.result);
  // Every other field is the one the content gives (the counts, the slice, the readable copies
  // of the study fields), and there is nothing else.
  const json expected = shard_json(version, commit, f.study.scenario.name, f.configuration, study, cases, f.result, f.spec);
  const json patch = json::diff(expected, j);
  if (!patch.empty()) {
    const json& op = patch.front();
    const std::string where = dotted(op.value("path", std::string()));
    const json::json_pointer pointer(op.value("path", std::string()));
    if (op.value("op", std::string()) == "add") throw bad(where, "unknown field");
    if (op.value("op", std::string()) == "remove") throw bad(where, "missing");
    throw bad(where, fmt::format("{} differs from what the shard holds ({})", shortened(j.at(pointer)),
                                 shortened(expected.at(pointer))));
  }
  return f;
}

MergedStudy merge_shards(std::vector<ShardFile> shards) {
  if (shards.empty()) throw InputError("merge", "no shard files given");
  const ShardFile& first = shards.front();
  auto differs = [&](const ShardFile& f) {
    const MonteCarloResult &a = first.result, &b = f.result;
    // The seed and the case count are in the configuration too: named first.
    if (a.seed != b.seed) return fmt::format("seed {} instead of {}", b.seed, a.seed);
    if (a.study_cases != b.study_cases) return fmt::format("a study of {} cases instead of {}", b.study_cases, a.study_cases);
    if (f.spec.count != first.spec.count) return fmt::format("one of {} shards instead of {}", f.spec.count, first.spec.count);
    if (const std::string d = study_difference(b, a); !d.empty()) return d;
    return std::string("the configuration differs");
  };
  for (const ShardFile& f : shards)
    if (f.identity != first.identity || f.spec.count != first.spec.count)
      throw InputError(f.path, fmt::format("belongs to another study than {}: {}", first.path, differs(f)));
  std::sort(shards.begin(), shards.end(), [](const ShardFile& a, const ShardFile& b) { return a.spec.index < b.spec.index; });
  for (std::size_t i = 1; i < shards.size(); ++i)
    if (shards[i].spec.index == shards[i - 1].spec.index)
      throw InputError(shards[i].path, fmt::format("shard {}/{} is given twice (also {})", shards[i].spec.index,
                                                   shards[i].spec.count, shards[i - 1].path));
  const std::int64_t count = first.spec.count;
  if (static_cast<std::int64_t>(shards.size()) != count) {
    std::string missing;
    std::size_t at = 0;
    int listed = 0;
    for (std::int64_t k = 0; k < count && listed < 10; ++k) {
      if (at < shards.size() && shards[at].spec.index == k) { ++at; continue; }
      missing += fmt::format("{}{}/{}", listed ? ", " : "", k, count);
      ++listed;
    }
    throw InputError("merge", fmt::format("{} of {} shards given; missing {}{}", shards.size(), count, missing,
                                          count - static_cast<std::int64_t>(shards.size()) > listed ? ", ..." : ""));
  }
  MergedStudy merged;
  merged.configuration = shards.front().study;
  merged.result = shards.front().result;
  merged.result.cases.clear();
  merged.result.cases.reserve(static_cast<std::size_t>(merged.result.study_cases));
  for (ShardFile& f : shards) {
    merged.result.threads_used = std::max(merged.result.threads_used, f.result.threads_used);
    for (MonteCarloCase& c : f.result.cases) merged.result.cases.push_back(std::move(c));
  }
  merged.result.processes = static_cast<int>(std::min<std::int64_t>(count, 1 << 30));
  tally_cases(merged.result);
  return merged;
}

}  // namespace sjacert
