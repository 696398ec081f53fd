#pragma once
/// Shard files: one slice of a Monte Carlo study (`montecarlo --shard K/S`) and the merge of a
/// complete set of them (`sjacert merge`).
///
/// A shard file is one JSON document: the study's identity (the configuration of the study as
/// TOML and its SHA-256, seed, case count, the box, criterion and integration, the sjacert
/// version and commit), which slice it holds, counts a reader can check by eye, and the cases
/// themselves bit for bit (analysis/simulation/monte_carlo.hpp's codec, base64) with their SHA-256.  The
/// merge of shards 0..S−1 of one study is the result the unsharded run gives: every case is
/// computed alike whatever slice holds it.
///
/// The embedded configuration is the one the study ran: the run settings (cases, seed,
/// criterion, integration) and the box it drew from are written into it, so that every study
/// field follows from it (and `montecarlo --config` on it reruns the same study).
///
/// identity_sha256 is the SHA-256 of, in solvers/byte_codec.hpp's encoding: the strings
/// "sjacert-montecarlo-shard", the format version (i64), the sjacert version and commit of the
/// file, the configuration TOML and the study settings (encode_study), and the shard count
/// (i64).  Every shard of one split of one study has the same identity.
///
/// A file is read only if it is exactly what this sjacert writes for what it holds: the
/// identity and payload hashes match, the version and commit are this build's, the study
/// settings are the ones the configuration gives, every readable field (seed, horizon, counts,
/// the slice, ...) is the one the content gives, and every case passes case_inconsistency (its
/// numbers are finite, its θ is the draw of its index inside the study's box, its verdict is
/// the criterion's).  Hashes stop accidents, not forgers: whoever recomputes them can only
/// write cases the study could have produced, which a rerun of the slice then confirms or not.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/simulation/monte_carlo.hpp"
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
  std::string configuration;  ///< the configuration of the study (TOML)
  Configuration study;        ///< `configuration` parsed
  MonteCarloResult result;    ///< the shard's cases (study fields from the identity)
};

/// Parses and checks one shard file (see the file comment).  Throws InputError naming `path`,
/// the field (and for a case, its index) and what is wrong.
ShardFile parse_shard_file(const std::string& text, const std::string& path);

struct MergedStudy {
  Configuration configuration;
  MonteCarloResult result;
};

/// The study of a complete set of shards, in any order.  Throws InputError naming the file
/// for a shard of another study (and what differs), a duplicated shard, or the missing ones.
MergedStudy merge_shards(std::vector<ShardFile> shards);

}  // namespace sjacert
