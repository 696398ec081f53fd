// Shard files: base64, the round trip of a shard, and the merge of a complete set.
#include <catch2/catch.hpp>

#include "model/input_error.hpp"
#include "reports/shard_file.hpp"
#include "reports/simulation_report.hpp"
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
