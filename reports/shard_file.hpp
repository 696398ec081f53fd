#pragma once
/// Shard files: one slice of a Monte Carlo study (`montecarlo --shard K/S`) and the merge of a
/// complete set of them (`sjacert merge`).
///
/// A shard file is one JSON document: the study's identity (the resolved configuration as
/// TOML and its SHA-256, seed, case count, the box, criterion and integration, the sjacert
/// version and commit), which slice it holds, counts a reader can check by eye, and the cases
/// themselves bit for bit (analysis/monte_carlo.hpp's codec, base64) with their SHA-256.  The
/// merge of shards 0..S−1 of one study is the result the unsharded run gives: every case is
/// computed alike whatever slice holds it.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/monte_carlo.hpp"
#include "model/configuration.hpp"

namespace sjacert {

/// RFC 4648 base64 (with padding) of bytes, and its inverse: nullopt for anything that is not
/// canonical base64 (a wrong length, a foreign character, padding inside).
std::string base64_encode(std::string_view bytes);
std::optional<std::string> base64_decode(std::string_view text);

/// Shard `index` of `count` (0 ≤ index < count).
struct ShardSpec {
  std::int64_t index = 0;
  std::int64_t count = 1;
};

/// The shard file of `result` (a study run with options.range = shard_cases(…, spec)).
std::string shard_file_text(const Configuration& configuration, const MonteCarloResult& result, ShardSpec spec);

/// One shard file as read.
struct ShardFile {
  std::string path;
  ShardSpec spec;
  std::string identity;       ///< SHA-256 over everything that must agree between shards
  std::string configuration;  ///< the resolved configuration (TOML)
  MonteCarloResult result;    ///< the shard's cases (study fields from the identity)
};

/// Parses and checks one shard file (format, SHA-256 of the cases, the slice it claims).
/// Throws InputError naming `path` and what is wrong.
ShardFile parse_shard_file(const std::string& text, const std::string& path);

struct MergedStudy {
  Configuration configuration;
  MonteCarloResult result;
};

/// The study of a complete set of shards, in any order.  Throws InputError naming the file
/// for a shard of another study (and what differs), a duplicated shard, or the missing ones.
MergedStudy merge_shards(std::vector<ShardFile> shards);

}  // namespace sjacert
