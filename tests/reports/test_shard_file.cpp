// Shard files: base64, the round trip of a shard, the merge of a complete set, and the refusal
// of edited and forged shards (hashes recomputed as a forger would, from the recipe the header
// documents).
#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "model/input_error.hpp"
#include "model/sha256.hpp"
#include "reports/shard_file.hpp"
#include "reports/simulation_report.hpp"
#include "reports/version.hpp"
#include "solvers/byte_codec.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

MonteCarloOptions study(std::int64_t cases, std::uint64_t seed) {
  MonteCarloOptions o;
  o.simulation.horizon = 3.0;
  o.settings.cases = cases;
  o.settings.seed = seed;
  return o;
}

std::vector<ShardFile> shards_of(const Configuration& c, MonteCarloOptions o, std::int64_t count) {
  std::vector<ShardFile> files;
  for (std::int64_t k = 0; k < count; ++k) {
    o.range = shard_cases(o.settings.cases, k, count);
    const std::string text = shard_file_text(c, run_monte_carlo(c.scenario, o), {k, count});
    files.push_back(parse_shard_file(text, "shard" + std::to_string(k) + ".json"));
  }
  return files;
}

}  // namespace

TEST_CASE("base64 follows RFC 4648", "[reports][shard]") {
  // The test vectors of RFC 4648, section 10.
  const std::pair<const char*, const char*> vectors[] = {{"", ""},         {"f", "Zg=="},         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"}, {"foob", "Zm9vYg=="}, {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (auto [plain, coded] : vectors) {
    CHECK(base64_encode(plain) == coded);
    CHECK(base64_decode(coded) == std::optional<std::string>(plain));
  }
  std::string all;
  for (int b = 0; b < 256; ++b) all += static_cast<char>(b);
  CHECK(base64_decode(base64_encode(all)) == std::optional<std::string>(all));
  for (const char* bad : {"Zg=", "Z===", "Zm9v!A==", "Zg==Zm8=", "=Zg="}) CHECK_FALSE(base64_decode(bad));
}

TEST_CASE("the shards of a study merge into the unsharded run", "[reports][shard]") {
  const Configuration c = load_preset_configuration("bantam");
  const MonteCarloOptions o = study(10, 3);
  const MonteCarloResult whole = run_monte_carlo(c.scenario, o);
  std::vector<ShardFile> files = shards_of(c, o, 3);
  std::swap(files[0], files[2]);  // any order
  const MergedStudy merged = merge_shards(files);
  CHECK(merged.configuration.scenario.name == c.scenario.name);
  // What the report writes from either is the same text.
  CHECK(monte_carlo_cases_csv(merged.result) == monte_carlo_cases_csv(whole));
  nlohmann::json a = monte_carlo_json(c.scenario, whole), b = monte_carlo_json(merged.configuration.scenario, merged.result);
  for (const char* execution : {"threads", "processes"}) {
    a.erase(execution);
    b.erase(execution);
  }
  CHECK(a == b);
}

TEST_CASE("a shard set that is not one study exactly once is refused, naming the file", "[reports][shard]") {
  const Configuration c = load_preset_configuration("bantam");
  const std::vector<ShardFile> files = shards_of(c, study(7, 3), 3);
  auto message = [](std::vector<ShardFile> set) {
    try {
      merge_shards(std::move(set));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK_THAT(message({files[0], files[1], files[1], files[2]}), Catch::Contains("shard1.json: shard 1/3 is given twice"));
  CHECK_THAT(message({files[0], files[2]}), Catch::Contains("missing 1/3"));
  const std::vector<ShardFile> other = shards_of(c, study(7, 4), 3);
  CHECK_THAT(message({files[0], other[1], files[2]}), Catch::Contains("seed 4 instead of 3"));
  const std::vector<ShardFile> longer = shards_of(c, study(8, 3), 3);
  CHECK_THAT(message({files[0], longer[1], files[2]}), Catch::Contains("a study of 8 cases instead of 7"));
  Configuration edited = c;
  edited.scenario.gains.gamma *= 2.0;
  const std::vector<ShardFile> foreign = shards_of(edited, study(7, 3), 3);
  CHECK_THAT(message({files[0], foreign[1], files[2]}), Catch::Contains("the configuration differs"));
  CHECK(message(files) == "accepted");
}

TEST_CASE("an edited or damaged shard file is refused", "[reports][shard]") {
  const Configuration c = load_preset_configuration("bantam");
  MonteCarloOptions o = study(6, 3);
  o.range = shard_cases(6, 1, 2);
  const std::string text = shard_file_text(c, run_monte_carlo(c.scenario, o), {1, 2});
  CHECK_NOTHROW(parse_shard_file(text, "s.json"));
  nlohmann::json j = nlohmann::json::parse(text);
  auto refused = [](const nlohmann::json& doc, const char* what) {
    try {
      parse_shard_file(doc.dump(), "s.json");
    } catch (const InputError& e) {
      return std::string(e.what()).find(what) != std::string::npos;
    }
    return false;
  };
  nlohmann::json seed = j;  // the identity no longer matches the study it describes
  seed["study"]["configuration"] = seed["study"]["configuration"].get<std::string>() + "\n# edited\n";
  CHECK(refused(seed, "study.identity_sha256"));
  nlohmann::json cases = j;  // another slice than the file claims
  cases["shard"]["index"] = 0;
  CHECK(refused(cases, "does not hold cases 0..2"));
  nlohmann::json payload = j;
  std::string coded = payload["payload"]["cases"];
  coded[10] = coded[10] == 'A' ? 'B' : 'A';
  payload["payload"]["cases"] = coded;
  CHECK(refused(payload, "payload.sha256"));
  nlohmann::json format = j;
  format["format"] = "something else";
  CHECK(refused(format, "not a shard file"));
  CHECK_THROWS_AS(parse_shard_file("{", "s.json"), InputError);
}

namespace {

using nlohmann::json;

/// What parse_shard_file says about a document (or "accepted").
std::string verdict(const json& doc) {
  try {
    parse_shard_file(doc.dump(), "s.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

/// The identity of a shard document, recomputed from its fields by the recipe of
/// reports/shard_file.hpp (as a forger would).
std::string forged_identity(const json& doc) {
  ByteWriter w;
  w.put_string("sjacert-montecarlo-shard");
  w.put_i64(doc["format_version"].get<std::int64_t>());
  w.put_string(doc["sjacert"]["version"].get<std::string>());
  w.put_string(doc["sjacert"]["commit"].get<std::string>());
  w.put_string(doc["study"]["configuration"].get<std::string>());
  w.put_string(*base64_decode(doc["study"]["settings"].get<std::string>()));
  w.put_i64(doc["shard"]["count"].get<std::int64_t>());
  return sha256_hex(w.take());
}

/// Every hash of the document recomputed, and the counts made to agree with the cases.
json resigned(json doc, const std::vector<MonteCarloCase>& cases) {
  const std::string bytes = encode_cases(cases);
  doc["payload"]["cases"] = base64_encode(bytes);
  doc["payload"]["sha256"] = sha256_hex(bytes);
  std::int64_t converged = 0;
  for (const MonteCarloCase& c : cases) converged += c.converged ? 1 : 0;
  doc["shard"]["converged"] = converged;
  doc["study"]["configuration_sha256"] = sha256_hex(doc["study"]["configuration"].get<std::string>());
  doc["study"]["identity_sha256"] = forged_identity(doc);
  return doc;
}

std::vector<MonteCarloCase> cases_of(const json& doc) {
  const MonteCarloResult header = decode_study(*base64_decode(doc["study"]["settings"].get<std::string>()));
  return decode_cases(*base64_decode(doc["payload"]["cases"].get<std::string>()), header.simulation);
}

/// Shard 1 of 2 of a 6-case bantam study over ±30 % (seed 3, 12 s): cases 3, 4, 5, converged.
json real_shard() {
  const Configuration c = load_preset_configuration("bantam");
  MonteCarloOptions o;
  o.simulation.horizon = 12.0;
  o.settings.cases = 6;
  o.settings.seed = 3;
  const RelativeBounds b = RelativeBounds::symmetric(Eigen::VectorXd::Constant(c.scenario.m(), 0.3));
  o.box = DeviationBox{b, b};
  o.range = shard_cases(6, 1, 2);
  return json::parse(shard_file_text(c, run_monte_carlo(c.scenario, o), {1, 2}));
}

}  // namespace

TEST_CASE("a shard embeds the configuration of its study, which reruns it bit for bit", "[reports][shard]") {
  const json doc = real_shard();
  REQUIRE(verdict(doc) == "accepted");
  const ShardFile f = parse_shard_file(doc.dump(), "s.json");
  // The study's seed, cases, horizon and box, not the preset's, are in the configuration.
  CHECK(f.study.run.montecarlo.seed == 3);
  CHECK(f.study.run.montecarlo.cases == 6);
  CHECK(f.study.run.simulation.horizon == 12.0);
  CHECK(f.study.scenario.uncertainty.theta1.minus == Eigen::VectorXd::Constant(f.study.scenario.m(), 0.3));
  MonteCarloOptions again = monte_carlo_options(f.study.run);
  again.range = shard_cases(6, 1, 2);
  const json rerun = json::parse(shard_file_text(f.study, run_monte_carlo(f.study.scenario, again), {1, 2}));
  CHECK(rerun["payload"] == doc["payload"]);
  CHECK(rerun["shard"] == doc["shard"]);
  CHECK(rerun["study"]["settings"] == doc["study"]["settings"]);
}

TEST_CASE("a shard of diverged cases is read (their errors are +inf, as the simulator writes them)", "[reports][shard]") {
  const Configuration c = testing::unstable_scalar();
  MonteCarloOptions o = monte_carlo_options(c.run);
  o.settings.cases = 3;
  const MonteCarloResult r = run_monte_carlo(c.scenario, o);
  REQUIRE(r.diverged == 3);
  CHECK(std::isinf(r.cases[0].simulation.summary.tail_max_error));
  const ShardFile f = parse_shard_file(shard_file_text(c, r, {0, 1}), "s.json");
  CHECK(f.result.diverged == 3);
  CHECK(f.result.converged == 0);
}

TEST_CASE("each edited field of a shard is refused, naming it", "[reports][shard]") {
  const json doc = real_shard();
  auto edited = [&](const char* section, const char* key, json value) {
    json d = doc;
    d[section][key] = std::move(value);
    return verdict(d);
  };
  // Readable copies of the identity: the hash does not cover them, the comparison does.
  CHECK_THAT(edited("study", "seed", 4), Catch::Contains("s.json: study.seed: 4 differs from what the shard holds (3)"));
  CHECK_THAT(edited("study", "cases", 60), Catch::Contains("study.cases: 60 differs"));
  CHECK_THAT(edited("study", "horizon", 20.0), Catch::Contains("study.horizon: 20.0 differs from what the shard holds (12.0)"));
  CHECK_THAT(edited("study", "step", 0.002), Catch::Contains("study.step"));
  CHECK_THAT(edited("study", "integrator", "dopri5"), Catch::Contains("study.integrator"));
  CHECK_THAT(edited("study", "scenario", "other"), Catch::Contains("study.scenario"));
  CHECK_THAT(edited("study", "configuration_sha256", std::string(64, '0')), Catch::Contains("study.configuration_sha256"));
  json box = doc;
  box["study"]["theta1_deviation"]["plus"][0] = 0.9;
  CHECK_THAT(verdict(box), Catch::Contains("study.theta1_deviation.plus.0"));
  // The slice and its counts.
  CHECK_THAT(edited("shard", "first_case", 0), Catch::Contains("shard.first_case"));
  CHECK_THAT(edited("shard", "cases", 2), Catch::Contains("shard.cases"));
  CHECK_THAT(edited("shard", "converged", 0), Catch::Contains("shard.converged"));
  CHECK_THAT(edited("shard", "diverged", 1), Catch::Contains("shard.diverged"));
  CHECK_THAT(edited("shard", "index", 0), Catch::Contains("does not hold cases 0..2 of shard 0/2"));
  CHECK_THAT(edited("payload", "encoding", "hex"), Catch::Contains("payload.encoding"));
  CHECK_THAT(edited("payload", "extra", 1), Catch::Contains("payload.extra: unknown field"));
  json extra = doc;
  extra["note"] = "injected";
  CHECK_THAT(verdict(extra), Catch::Contains("note: unknown field"));
  // Fields the identity covers: an edit breaks the hash.
  CHECK_THAT(edited("shard", "count", 3), Catch::Contains("study.identity_sha256: does not match"));
  CHECK_THAT(edited("sjacert", "version", "0.0.1"), Catch::Contains("study.identity_sha256: does not match"));
  CHECK_THAT(edited("sjacert", "commit", "abc"), Catch::Contains("study.identity_sha256: does not match"));
}

TEST_CASE("an edited identity field is refused when the forger recomputes the hashes", "[reports][shard]") {
  const json doc = real_shard();
  const std::vector<MonteCarloCase> cases = cases_of(doc);
  REQUIRE(verdict(resigned(doc, cases)) == "accepted");  // resigning alone changes nothing
  SECTION("the version and commit: only this build's are read") {
    json d = doc;
    d["sjacert"]["version"] = "0.0.1";
    CHECK_THAT(verdict(resigned(d, cases)), Catch::Contains("s.json: sjacert: written by sjacert 0.0.1"));
    d = doc;
    d["sjacert"]["commit"] = "forged";
    CHECK_THAT(verdict(resigned(d, cases)), Catch::Contains("(commit forged)"));
  }
  SECTION("the shard count: the slice no longer holds the right cases") {
    json d = doc;
    d["shard"]["count"] = 3;
    CHECK_THAT(verdict(resigned(d, cases)), Catch::Contains("payload: does not hold cases 2..3 of shard 1/3"));
  }
  SECTION("the study settings (seed, cases, horizon) against the embedded configuration") {
    MonteCarloResult header = decode_study(*base64_decode(doc["study"]["settings"].get<std::string>()));
    for (int field = 0; field < 3; ++field) {
      MonteCarloResult h = header;
      if (field == 0) h.seed = 4;
      if (field == 1) h.study_cases = 60;
      if (field == 2) h.simulation.horizon = 20.0;
      json d = doc;
      d["study"]["settings"] = base64_encode(encode_study(h));
      const std::string v = verdict(resigned(d, cases));
      CHECK_THAT(v, Catch::Contains("study.settings: not the study its configuration gives"));
      CHECK_THAT(v, Catch::Contains(field == 0 ? "seed 4 instead of 3" : field == 1 ? "60 cases instead of 6"
                                                                                     : "horizon 20 instead of 12"));
    }
  }
  SECTION("the seed edited in the configuration and the settings alike: the cases are not its draws") {
    json d = doc;
    std::string toml = d["study"]["configuration"];
    const auto at = toml.find("\nseed = 3\n");
    REQUIRE(at != std::string::npos);
    toml.replace(at, 10, "\nseed = 4\n");
    d["study"]["configuration"] = toml;
    MonteCarloResult h = decode_study(*base64_decode(doc["study"]["settings"].get<std::string>()));
    h.seed = 4;
    d["study"]["settings"] = base64_encode(encode_study(h));
    d["study"]["seed"] = 4;
    CHECK_THAT(verdict(resigned(d, cases)),
               Catch::Contains("payload: case 3: its parameters are not the draw of case 3 of seed 4"));
  }
}

TEST_CASE("a forged payload with recomputed hashes is refused, naming the case", "[reports][shard]") {
  const json doc = real_shard();
  const std::vector<MonteCarloCase> real = cases_of(doc);
  auto forged = [&](auto&& edit) {
    std::vector<MonteCarloCase> cases = real;
    edit(cases[1]);  // case 4
    return verdict(resigned(doc, cases));
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THAT(forged([&](MonteCarloCase& c) { c.simulation.summary.tail_max_error = nan; }),
             Catch::Contains("s.json: payload: case 4: tail_max_error = nan"));
  CHECK_THAT(forged([&](MonteCarloCase& c) { c.simulation.summary.rms_error = nan; }),
             Catch::Contains("payload: case 4: rms_error = nan"));
  CHECK_THAT(forged([&](MonteCarloCase& c) { c.theta1_ratio(0) = nan; }), Catch::Contains("case 4: a parameter ratio"));
  CHECK_THAT(forged([&](MonteCarloCase& c) { c.theta1_ratio(0) = -5.0; }),
             Catch::Contains("case 4: theta1_ratio[0] = -5 is outside the study's box [0.7, 1.3]"));
  CHECK_THAT(forged([&](MonteCarloCase& c) { c.theta2_ratio(1) = 1.31; }),
             Catch::Contains("case 4: theta2_ratio[1] = 1.31 is outside"));
  // Inside the box, but not the draw of (seed, index).
  CHECK_THAT(forged([&](MonteCarloCase& c) {
               c.theta1_ratio(0) = 1.0;
               c.simulation.theta.theta1(0) = load_preset("bantam").theta_hat.theta1(0);
             }),
             Catch::Contains("case 4: its parameters are not the draw of case 4 of seed 3"));
  CHECK_THAT(forged([&](MonteCarloCase& c) { c.max_relative_deviation = 0.0; }),
             Catch::Contains("case 4: max_relative_deviation = 0"));
  // A "converged" case whose tail error says otherwise, and the other way round.
  REQUIRE(real[1].converged);
  CHECK_THAT(forged([&](MonteCarloCase& c) { c.simulation.summary.tail_max_error = 1.0; }),
             Catch::Contains("case 4: recorded as converged, but status completed with a tail error of 1"));
  CHECK_THAT(forged([&](MonteCarloCase& c) { c.converged = false; }), Catch::Contains("case 4: recorded as not converged"));
  CHECK_THAT(forged([&](MonteCarloCase& c) { c.simulation.status = SimulationStatus::Diverged; }),
             Catch::Contains("case 4: recorded as converged, but status diverged"));
  CHECK_THAT(forged([&](MonteCarloCase& c) { c.simulation.summary.final_error = -1.0; }),
             Catch::Contains("case 4: final_error = -1"));
  CHECK_THAT(forged([&](MonteCarloCase& c) { c.simulation.summary.final_error = std::numeric_limits<double>::infinity(); }),
             Catch::Contains("case 4: final_error = inf (must be finite"));
  CHECK_THAT(forged([&](MonteCarloCase& c) { c.simulation.summary.steps = -1; }), Catch::Contains("case 4: a negative step count"));
  CHECK_THAT(forged([&](MonteCarloCase& c) { c.simulation.series.t = Eigen::VectorXd::Zero(2); }),
             Catch::Contains("case 4: holds a time series"));
  CHECK_THAT(forged([&](MonteCarloCase& c) { c.index = 7; }), Catch::Contains("payload: does not hold cases 3..5"));
}
