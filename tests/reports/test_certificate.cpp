#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "model/input_error.hpp"
#include "reports/certificate.hpp"
#include "reports/sampled_fields.hpp"
#include "reports/review_report.hpp"
#include "model/scenario_io.hpp"
#include "model/sha256.hpp"
#include "support/option_refusal.hpp"

using namespace sjacert;
using nlohmann::json;

TEST_CASE("SHA-256 of the FIPS 180-4 example messages", "[reports][certificate]") {
  CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(sha256_hex(std::string(1000000, 'a')) == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("SHA-256 at the padding boundaries (one or two final blocks)", "[reports][certificate]") {
  // Digests of n times 'a' from a second implementation (Python's hashlib): 55 bytes is the
  // longest message whose padding fits one block, 56 the shortest that needs two.
  CHECK(sha256_hex(std::string(55, 'a')) == "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  CHECK(sha256_hex(std::string(56, 'a')) == "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  CHECK(sha256_hex(std::string(63, 'a')) == "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34");
  CHECK(sha256_hex(std::string(64, 'a')) == "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
  CHECK(sha256_hex(std::string(119, 'a')) == "31eba51c313a5c08226adf18d4a359cfdfd8d2e816b13f4af952f7ea6584dcfb");
}

namespace {

/// A minimal certificate: a scenario with its hash, one exact and one sampled number.
json small_certificate() {
  const std::string toml = "[scenario]\nname = 'x'\n";
  return {{"format", std::string(kCertificateFormat)},
          {"format_version", kCertificateFormatVersion},
          {"review", {{"depth", "quick"}}},
          {"scenario", {{"toml", toml}, {"sha256", sha256_hex(toml)}, {"source", "preset:x"}}},
          {"results",
           {{"point", {{"dominance", {{"epsilon", 0.25}}}}},
            {"monte_carlo", {{"cases", json::array({{{"rms_error", 1.0}}})}, {"converged", 20}, {"seed", 1}}}}},
          {"reproduction", {{"command", "sjacert review --preset x --quick"},
                            {"sjacert_version", "1.0.0"},
                            {"git_commit", "abc1234"},
                            {"seeds", {{"monte_carlo", 1}}}}},
          {"environment", {{"date", "2026-01-01T00:00:00Z"},
                           {"argv", json::array({"sjacert", "review", "--quick", "--threads", "2"})},
                           {"threads", 2},
                           {"processes", 1},
                           {"run_times", {{"point", 0.5}}}}},
          {"verification", {{"sampled", certificate_sampled_fields()}}}};
}

bool names(const VerificationResult& v, const std::string& field) {
  for (const FieldDifference& d : v.differences)
    if (d.field == field) return true;
  return false;
}

}  // namespace

TEST_CASE("verification: the environment of another machine is reported, not compared", "[reports][certificate]") {
  const json recorded = small_certificate();
  json recomputed = recorded;
  recomputed["environment"]["date"] = "2030-06-01T12:00:00Z";
  recomputed["environment"]["argv"] = json::array({"sjacert", "review", "--verify", "c.json"});
  recomputed["environment"]["threads"] = 64;
  recomputed["environment"]["processes"] = 2;
  recomputed["environment"]["run_times"]["point"] = 9.75;
  const VerificationResult v = verify_certificate(recorded, recomputed);
  CHECK(v.status == VerificationStatus::Reproduced);
  CHECK(v.differences.empty());
  CHECK(v.reported_fields == 9);  // date, 5 argv entries, threads, processes, one run time
  CHECK(v.tolerance_fields >= 1);
}

TEST_CASE("verification: a thread count or injected field anywhere else is a difference", "[reports][certificate]") {
  const json recorded = small_certificate();
  auto differences = [&](const json& forged) { return verify_certificate(forged, recorded); };
  json forged = recorded;
  forged["results"]["point"]["threads"] = 2;  // no key is ignored for its name
  VerificationResult v = differences(forged);
  CHECK(v.status == VerificationStatus::Differs);
  CHECK(names(v, "/results/point/threads"));
  forged = recorded;
  forged["reproduction"]["seeds"]["monte_carlo"] = 2;
  CHECK(names(differences(forged), "/reproduction/seeds/monte_carlo"));
  forged = recorded;
  forged["reproduction"]["git_commit"] = "forged";
  CHECK(names(differences(forged), "/reproduction/git_commit"));
  forged = recorded;
  forged["reproduction"]["sjacert_version"] = "9.9.9";
  CHECK(names(differences(forged), "/reproduction/sjacert_version"));
  forged = recorded;
  forged["reproduction"]["command"] = "sjacert review --preset x";
  CHECK(names(differences(forged), "/reproduction/command"));
  forged = recorded;
  forged["reproduction"]["note"] = "injected";
  CHECK(names(differences(forged), "/reproduction/note"));
  // In the environment too the fields are a certificate's, each of its type.
  forged = recorded;
  forged["environment"]["note"] = "injected";
  v = differences(forged);
  REQUIRE(v.differences.size() == 1);
  CHECK(v.differences[0].field == "/environment/note");
  CHECK(v.differences[0].rule == FieldRule::Reported);
  forged = recorded;
  forged["environment"]["threads"] = "all of them";
  CHECK(names(differences(forged), "/environment/threads"));
  forged = recorded;
  forged["environment"]["argv"].push_back(json::object({{"nested", 1}}));
  CHECK(names(differences(forged), "/environment/argv/5"));
  forged = recorded;
  forged["environment"]["run_times"]["extra_stage"] = 1.0;
  CHECK(names(differences(forged), "/environment/run_times/extra_stage"));
  forged = recorded;
  forged.erase("environment");
  CHECK(names(differences(forged), "/environment"));
}

TEST_CASE("the reproduction command is the review's, from the scenario's source, depth and skipped stages",
          "[reports][certificate]") {
  CHECK(review_command("preset:bantam", ReviewDepth::Full, {}) == "sjacert review --preset bantam");
  CHECK(review_command("preset:bantam + my gains.toml", ReviewDepth::Quick, {ReviewStage::Region, ReviewStage::Design}) ==
        "sjacert review --preset bantam --config 'my gains.toml' --quick --skip design,region");
  CHECK(review_command("a.toml + <stdin>", ReviewDepth::Full, {}) == "sjacert review --config a.toml --config -");
}

TEST_CASE("verification: an exact number must agree bit for bit", "[reports][certificate]") {
  const json recorded = small_certificate();
  json recomputed = recorded;
  // The next double after 0.25: one ulp is a difference for a deterministic number.
  recomputed["results"]["point"]["dominance"]["epsilon"] = std::nextafter(0.25, 1.0);
  const VerificationResult v = verify_certificate(recorded, recomputed);
  CHECK(v.status == VerificationStatus::Differs);
  REQUIRE(v.differences.size() == 1);
  CHECK(v.differences[0].field == "/results/point/dominance/epsilon");
  CHECK(v.differences[0].rule == FieldRule::Exact);
}

TEST_CASE("verification: a sampled number agrees within the relative tolerance", "[reports][certificate]") {
  const json recorded = small_certificate();
  json recomputed = recorded;
  const VerificationOptions options;  // relative 1e-6
  recomputed["results"]["monte_carlo"]["cases"][0]["rms_error"] = 1.0 + 0.5 * options.relative_tolerance;
  CHECK(verify_certificate(recorded, recomputed, options).status == VerificationStatus::Reproduced);
  recomputed["results"]["monte_carlo"]["cases"][0]["rms_error"] = 1.0 + 2.0 * options.relative_tolerance;
  const VerificationResult v = verify_certificate(recorded, recomputed, options);
  CHECK(v.status == VerificationStatus::Differs);
  CHECK(names(v, "/results/monte_carlo/cases/0/rms_error"));
  // Counts of a sampled study are integers: exact even there.
  recomputed = recorded;
  recomputed["results"]["monte_carlo"]["converged"] = 19;
  const VerificationResult c = verify_certificate(recorded, recomputed, options);
  REQUIRE(c.differences.size() == 1);
  CHECK(c.differences[0].rule == FieldRule::Exact);
}

TEST_CASE("verification: the blocks' statements of their sampled numbers decide, and are compared",
          "[reports][certificate]") {
  const VerificationOptions options;
  const json recorded = small_certificate();
  // A certificate written before the blocks stated their sampled numbers: the recomputed
  // statements decide, and their absence is no difference.
  json older = recorded;
  older["verification"].erase("sampled");
  json recomputed = recorded;
  recomputed["results"]["monte_carlo"]["cases"][0]["rms_error"] = 1.0 + 0.5 * options.relative_tolerance;
  const VerificationResult v = verify_certificate(older, recomputed, options);
  CHECK(v.status == VerificationStatus::Reproduced);
  CHECK(v.tolerance_fields == 1);
  // A recorded certificate that calls the point block sampled does not loosen its comparison:
  // the recomputed statements decide, and the recorded one is itself a difference.
  json forged = recorded;
  forged["verification"]["sampled"]["/results/point"] = "all";
  json shifted = recorded;
  shifted["results"]["point"]["dominance"]["epsilon"] = 0.25 * (1.0 + 0.5 * options.relative_tolerance);
  const VerificationResult f = verify_certificate(forged, shifted, options);
  CHECK(names(f, "/results/point/dominance/epsilon"));
  CHECK(names(f, "/verification/sampled/~1results~1point"));
  for (const FieldDifference& d : f.differences) CHECK(d.rule == FieldRule::Exact);
  // Without any statement, nothing but an object's own sampled guarantee is sampled.
  json bare = recorded;
  bare["verification"].erase("sampled");
  json bare_recomputed = bare;
  bare_recomputed["results"]["monte_carlo"]["cases"][0]["rms_error"] = 1.0 + 0.5 * options.relative_tolerance;
  CHECK(verify_certificate(bare, bare_recomputed, options).status == VerificationStatus::Differs);
  bare["results"]["monte_carlo"]["guarantee"] = "sampled (20 cases, seed 1)";
  bare_recomputed["results"]["monte_carlo"]["guarantee"] = "sampled (20 cases, seed 1)";
  CHECK(verify_certificate(bare, bare_recomputed, options).status == VerificationStatus::Reproduced);
}

TEST_CASE("every block of a certificate states its sampled numbers, and every statement names a block",
          "[reports][certificate]") {
  const json statements = certificate_sampled_fields();
  // The blocks a review writes under /results, the robustness stage's three among them.
  for (const char* block : {"/results/point", "/results/box", "/results/envelope", "/results/design",
                            "/results/monte_carlo", "/results/region", "/results/optimization",
                            "/results/robustness/falsification", "/results/robustness/margins",
                            "/results/robustness/sampled_data"}) {
    INFO(block);
    CHECK(statements.contains(block));
  }
  CHECK(statements.size() == 10);
  for (const auto& [pointer, fields] : statements.items()) {
    INFO(pointer);
    const SampledFields f = SampledFields::from_json(fields);
    CHECK(f.to_json() == fields);  // the statement reads back as written
    CHECK((f.whole || !f.members.empty()));
  }
}

TEST_CASE("verification: an edited scenario no longer matches its SHA-256", "[reports][certificate]") {
  json recorded = small_certificate();
  const json recomputed = recorded;
  recorded["scenario"]["toml"] = "[scenario]\nname = 'y'\n";
  const VerificationResult v = verify_certificate(recorded, recomputed);
  CHECK(v.status == VerificationStatus::Differs);
  CHECK(names(v, "/scenario/sha256"));
}

TEST_CASE("a document that is not a certificate is bad input naming the key", "[reports][certificate]") {
  json c = small_certificate();
  CHECK(read_certificate_input(c, "c.json").depth == ReviewDepth::Quick);
  CHECK(read_certificate_input(c, "c.json").source == "preset:x");
  c["format"] = "something else";
  CHECK_THROWS_AS(read_certificate_input(c, "c.json"), InputError);
  c = small_certificate();
  c["review"]["depth"] = "thorough";
  CHECK_THROWS_WITH(read_certificate_input(c, "c.json"), Catch::Matchers::Contains("review.depth"));
  c = small_certificate();
  c["scenario"].erase("toml");
  CHECK_THROWS_WITH(read_certificate_input(c, "c.json"), Catch::Matchers::Contains("scenario.toml"));
}

TEST_CASE("verification: the region's algebraic numbers are exact, its radii and basins within the tolerance",
          "[reports][certificate]") {
  json recorded = small_certificate();
  recorded["results"]["region"] = {
      {"points", json::array({{{"scale", 1.0},
                               {"certified", {{"paper", {{"test_margin", -2.5}, {"radius", 0.5}}}}},
                               {"basin_min", 37.0}}})},
      {"point", {{"epsilon", 1.0}, {"zeta_Nd1", 0.125}}}};
  const VerificationOptions options;
  const double close = 1.0 + 0.5 * options.relative_tolerance;
  json recomputed = recorded;
  recomputed["results"]["region"]["points"][0]["certified"]["paper"]["radius"] = 0.5 * close;
  recomputed["results"]["region"]["points"][0]["basin_min"] = 37.0 * close;
  recomputed["results"]["region"]["point"]["zeta_Nd1"] = 0.125 * close;
  CHECK(verify_certificate(recorded, recomputed, options).status == VerificationStatus::Reproduced);
  // One ulp of the (46) margin, of epsilon or of a scale is a difference.
  for (const char* pointer : {"/results/region/points/0/certified/paper/test_margin", "/results/region/point/epsilon",
                              "/results/region/points/0/scale"}) {
    json changed = recorded;
    double& x = changed[json::json_pointer(pointer)].get_ref<double&>();
    x = std::nextafter(x, 10.0);
    const VerificationResult v = verify_certificate(recorded, changed, options);
    REQUIRE(v.differences.size() == 1);
    CHECK(v.differences[0].field == pointer);
    CHECK(v.differences[0].rule == FieldRule::Exact);
  }
}

TEST_CASE("verification: the optimization's numbers are sampled, its counts and statuses exact",
          "[reports][certificate]") {
  json recorded = small_certificate();
  recorded["results"]["optimization"] = {{"status", "improved"},
                                         {"evaluations", 6},
                                         {"best", {{"gamma", 0.3}}},
                                         {"training", {{"best", {{"cost", 1.25}}}}}};
  const VerificationOptions options;
  json recomputed = recorded;
  recomputed["results"]["optimization"]["best"]["gamma"] = 0.3 * (1.0 + 0.5 * options.relative_tolerance);
  recomputed["results"]["optimization"]["training"]["best"]["cost"] = 1.25 * (1.0 + 0.5 * options.relative_tolerance);
  CHECK(verify_certificate(recorded, recomputed, options).status == VerificationStatus::Reproduced);
  recomputed["results"]["optimization"]["evaluations"] = 7;
  recomputed["results"]["optimization"]["status"] = "no_improvement";
  const VerificationResult v = verify_certificate(recorded, recomputed, options);
  CHECK(v.differences.size() == 2);
  for (const FieldDifference& d : v.differences) CHECK(d.rule == FieldRule::Exact);
}

TEST_CASE("a certificate's skipped stages are read back for --verify", "[reports][certificate]") {
  json c = small_certificate();
  CHECK(read_certificate_input(c, "c.json").skipped.empty());
  c["review"]["skipped"] = json::array({"region", "optimization"});
  CHECK(read_certificate_input(c, "c.json").skipped == std::set<ReviewStage>{ReviewStage::Region, ReviewStage::Optimization});
  c["review"]["skipped"] = json::array({"regoin"});
  CHECK_THROWS_WITH(read_certificate_input(c, "c.json"), Catch::Matchers::Contains("review.skipped"));
}

TEST_CASE("the review's Monte Carlo figures streamed during the run are those built from the held series",
          "[review]") {
  // Second method: the same quick review without the stream keeps every case's series, and its
  // files are built from them; every figure and data file must be the same text.
  Configuration c = load_preset_configuration("bantam");
  c.run.simulation.horizon = 4.0;
  c.run.montecarlo.cases = 45;  // more than the figures' trace limit: bands
  ReviewOptions o;
  o.depth = ReviewDepth::Quick;
  o.skip = {ReviewStage::Box, ReviewStage::Envelope, ReviewStage::Design, ReviewStage::Region,
            ReviewStage::Optimization, ReviewStage::Robustness};
  const ReviewResult held = run_review(c, o);
  REQUIRE(held.monte_carlo);
  ReviewMonteCarloStream streamed(c.scenario);
  o.monte_carlo_series = streamed.sink();
  const ReviewResult run = run_review(c, o);
  REQUIRE(run.monte_carlo);
  for (const MonteCarloCase& k : run.monte_carlo->cases) CHECK(k.simulation.series.samples() == 0);
  const ReviewOutputs a = review_outputs(held), b = review_outputs(run, &streamed);
  REQUIRE(a.figures.size() == b.figures.size());
  for (std::size_t k = 0; k < a.figures.size(); ++k) {
    CHECK(a.figures[k].file == b.figures[k].file);
    CHECK(a.figures[k].svg == b.figures[k].svg);
  }
  REQUIRE(a.data.size() == b.data.size());
  bool has_case0 = false;
  for (std::size_t k = 0; k < a.data.size(); ++k) {
    CHECK(a.data[k].first == b.data[k].first);
    CHECK(a.data[k].second == b.data[k].second);
    has_case0 = has_case0 || a.data[k].first == "data/case_000.csv";
  }
  CHECK(has_case0);
}

TEST_CASE("the verification's tolerance is refused when negative or not finite, naming it", "[certificate][options]") {
  using V = VerificationOptions;
  CHECK_NOTHROW(V{}.validate());
  for (double bad : {-1e-300, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()})
    sjacert::testing::refused<V>("relative_tolerance", [bad](V& o) { o.relative_tolerance = bad; });
  V exact;
  exact.relative_tolerance = 0.0;  // every sampled number bit for bit
  CHECK_NOTHROW(exact.validate());
}
