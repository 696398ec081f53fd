// One input of the shard-reader fuzzer (the reader of `sjacert merge`): any text must be read as a
// shard or refused with InputError (never another exception, a crash or a hang).  Hashes stop a
// fuzzer as they stop accidents, so the input is read a second time as a forger would present it:
// stamped with this build's version and with every hash recomputed (the recipe of
// reports/shard_file.hpp), which reaches the checks behind the hashes.  A shard that is read must
// write and read back to the same study, slice and cases, and must merge alone (S = 1) or be
// refused as incomplete.
#include "fuzz/harness.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "model/input_error.hpp"
#include "model/sha256.hpp"
#include "reports/shard_file.hpp"
#include "reports/version.hpp"
#include "solvers/byte_codec.hpp"

namespace sjacert::fuzz {

namespace {

using nlohmann::json;

void read_one(const std::string& text) {
  ShardFile f;
  try {
    f = parse_shard_file(text, "fuzz.json");
  } catch (const InputError&) {
    return;
  }
  // What is read writes and reads back to the same study, slice and cases.
  ShardFile g;
  try {
    g = parse_shard_file(shard_file_text(f.study, f.result, f.spec), "again.json");
  } catch (const InputError& e) {
    std::fprintf(stderr, "a shard that was read, written again, is refused: %s\n", e.what());
    std::abort();
  }
  if (g.spec.index != f.spec.index || g.spec.count != f.spec.count || encode_study(g.result) != encode_study(f.result) ||
      encode_cases(g.result.cases) != encode_cases(f.result.cases)) {
    std::fprintf(stderr, "a shard that was read, written again, holds another study, slice or cases\n");
    std::abort();
  }
  try {
    (void)merge_shards({f});
    if (f.spec.count != 1) {
      std::fprintf(stderr, "one shard of %lld merged as a complete study\n", static_cast<long long>(f.spec.count));
      std::abort();
    }
  } catch (const InputError& e) {
    if (f.spec.count == 1) {
      std::fprintf(stderr, "the only shard of a study does not merge: %s\n", e.what());
      std::abort();
    }
  }
}

/// The document with this build's version and every hash recomputed, or "" when it lacks the
/// fields a forger would need.
std::string resigned(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  try {
    if (!j.is_object()) return {};
    json& study = j.at("study");
    json& payload = j.at("payload");
    const auto settings = base64_decode(study.at("settings").get<std::string>());
    const auto cases = base64_decode(payload.at("cases").get<std::string>());
    if (!settings || !cases) return {};
    j["sjacert"] = {{"version", kVersion}, {"commit", kGitCommit}};
    const std::string toml = study.at("configuration").get<std::string>();
    ByteWriter w;
    w.put_string("sjacert-montecarlo-shard");
    w.put_i64(j.at("format_version").get<std::int64_t>());
    w.put_string(kVersion);
    w.put_string(kGitCommit);
    w.put_string(toml);
    w.put_string(*settings);
    w.put_i64(j.at("shard").at("count").get<std::int64_t>());
    study["identity_sha256"] = sha256_hex(w.take());
    study["configuration_sha256"] = sha256_hex(toml);
    payload["sha256"] = sha256_hex(*cases);
  } catch (const json::exception&) {
    return {};
  }
  return j.dump(1) + "\n";
}

}  // namespace

int shard_reader_one(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  read_one(text);
  if (const std::string forged = resigned(text); !forged.empty()) read_one(forged);
  return 0;
}

}  // namespace sjacert::fuzz
