// The command line's streamed outputs: a JSON document written entry by entry (write_json_text)
// against the same document built whole and dumped, and a staged output directory that appears
// whole on commit() and leaves nothing without it.
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "cli/common.hpp"

using namespace sjacert::cli;
namespace fs = std::filesystem;

namespace {

std::string key_name(char prefix, unsigned number) {
  std::string key(1, prefix);
  key.append(std::to_string(number));
  return key;
}

/// A random JSON value of bounded depth: objects, arrays, strings with quotes and newlines,
/// numbers, booleans and nulls.
nlohmann::json random_value(std::mt19937& rng, int depth) {
  std::uniform_int_distribution<int> kind(0, depth > 0 ? 6 : 3);
  switch (kind(rng)) {
    case 0: return nullptr;
    case 1: return std::uniform_real_distribution<double>(-1e6, 1e6)(rng);
    case 2: {
      std::string text = "a \"quoted\"\nline ";
      text.append(std::to_string(rng() % 100));
      return text;
    }
    case 3: return rng() % 2 == 0;
    case 4: return nlohmann::json::array();
    case 5: {
      nlohmann::json a = nlohmann::json::array();
      for (int i = 0, n = static_cast<int>(rng() % 4); i < n; ++i) a.push_back(random_value(rng, depth - 1));
      return a;
    }
    default: {
      nlohmann::json o = nlohmann::json::object();
      for (int i = 0, n = static_cast<int>(rng() % 4); i < n; ++i) o[key_name('k', rng() % 50)] = random_value(rng, depth - 1);
      return o;
    }
  }
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("a JSON document written entry by entry is the text of the whole document", "[cli][json]") {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    nlohmann::json head = nlohmann::json::object();
    for (int i = 0, n = static_cast<int>(rng() % 6); i < n; ++i) head[key_name('h', rng() % 30)] = random_value(rng, 2);
    // The array's key sorts anywhere among the others (nlohmann's objects keep their keys sorted).
    const std::string key = trial % 3 == 0 ? "cases" : trial % 3 == 1 ? "a" : "zz";
    head.erase(key);
    const auto count = static_cast<std::int64_t>(rng() % 5);
    std::vector<nlohmann::json> entries;
    for (std::int64_t i = 0; i < count; ++i) entries.push_back(random_value(rng, 3));
    nlohmann::json whole = head;
    whole[key] = nlohmann::json::array();
    for (const auto& e : entries) whole[key].push_back(e);
    std::string streamed;
    write_json_text(head, key, count, [&](std::int64_t i) { return entries[static_cast<std::size_t>(i)]; },
                    [&](std::string_view text) { streamed += text; });
    REQUIRE(streamed == json_text(whole));
  }
}

TEST_CASE("a staged output appears whole on commit and leaves nothing without it", "[cli][output]") {
  const fs::path root = fs::temp_directory_path() / ("sjacert-staged-" + std::to_string(std::random_device{}()));
  fs::create_directories(root);
  OutputOptions options;
  options.directory = (root / "out").string();
  {
    StagedOutput out(options);
    out.write("a.txt", "one");
    out.append("b.csv", "x\n");
    out.append("b.csv", "y\n");
    out.write("sub/c.svg", "<svg/>");
    CHECK_FALSE(fs::exists(root / "out"));
    out.commit();
  }
  CHECK(read(root / "out" / "a.txt") == "one");
  CHECK(read(root / "out" / "b.csv") == "x\ny\n");
  CHECK(read(root / "out" / "sub" / "c.svg") == "<svg/>");
  // Abandoned (an exception before commit): no target and no temporary directory beside it.
  options.directory = (root / "never").string();
  try {
    StagedOutput out(options);
    out.append("b.csv", "x\n");
    throw std::runtime_error("stop");
  } catch (const std::runtime_error&) {
  }
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(root)) entries += e.path().filename() != "out" ? 1 : 0;
  CHECK(entries == 0);
  fs::remove_all(root);
}
