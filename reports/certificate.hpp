#pragma once
/// certificate.json of `sjacert review`: every verdict and number of the review with its
/// guarantee, the full resolved scenario, and how to reproduce it; and its verification
/// (`sjacert review --verify`), which recomputes the review from the embedded scenario and
/// compares the two documents field by field.
///
/// Comparison rules (each field of the recomputed document against the recorded one):
///  * reported, not compared: the values in /environment — the command line as typed, the
///    compiler, the date, the threads and processes, the run times: where and how the review ran,
///    not what it found.  The block must still hold exactly a certificate's fields, each of its
///    JSON type (an injected field is a difference there too);
///  * within a relative tolerance (VerificationOptions::relative_tolerance, 1e-6 by default):
///    floating-point numbers of sampled quantities — the Monte Carlo study, the simulations of
///    the envelope and of the design validation, and everything derived from the ζ bounds
///    (β_required at θ̂ and over the box, p*_β, the sampled fractions); in the region block the
///    certified radii and levels, the guard bound, the box points and the basins; every number
///    of the optimization block (simulated costs, and the gains that minimise them) and of the
///    falsification block (simulated measures, the worst case a search found); the margins
///    read off a frequency response (the robustness block's channels, disk margins and worst
///    margins) — i.e. the
///    numbers that go through the C library's transcendental functions (the sine reference,
///    the gust) or through a time integration with a discontinuous right-hand side, whose last
///    bits may differ on another platform;
///  * exactly (bit for bit): everything else — every string, boolean, integer and null, every
///    count and verdict, /reproduction (the review command, the sjacert version and commit, the
///    seeds, the scenario's SHA-256), and every other floating-point number (S, T, the margins,
///    ε, the (46) and W tests — in the region block too —, the interval-verified bounds, p*, the
///    orderings and allocations, the region's scales and exact scaling windows).
/// Which numbers are sampled is stated by each block's producer (reports/sampled_fields.hpp;
/// certificate_sampled_fields), carried at /verification/sampled, and decided by the recomputed
/// certificate's statements; an object whose own "guarantee" begins with "sampled" is sampled
/// wherever it is.
/// A field that one document has and the other lacks is a difference, wherever it is (except
/// /verification/sampled in a certificate written before it was carried).  No
/// compared field depends on the machine (a message never states the thread count), so a
/// certificate verifies on another core count and under `mpirun`.  On the build that wrote a
/// certificate every number reproduces bit for bit (every stage is seeded and independent of
/// the thread count); the tolerance matters only across platforms.

#include <array>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/review/review.hpp"

namespace sjacert {

inline constexpr std::string_view kCertificateFormat = "sjacert-review-certificate";
inline constexpr int kCertificateFormatVersion = 1;

/// Where and how a review was run; filled by the command line.
struct ReviewProvenance {
  std::vector<std::string> argv;  ///< the exact command line
  std::string date;               ///< ISO 8601, UTC
  double report_seconds = 0.0;    ///< rendering of figures, data and HTML
  int processes = 1;              ///< the ranks of an MPI run
};

/// The command line of this process exactly as given (Linux: /proc/self/cmdline), else `fallback`.
std::vector<std::string> process_command_line(std::vector<std::string> fallback);

/// The time now, ISO 8601 in UTC ("2026-12-20T02:30:00Z").
std::string utc_timestamp();

/// "gcc 12.2.0" or "clang 14.0.6": the compiler of this binary (__VERSION__).
std::string compiler_description();

/// The argument vector as one shell command line (arguments quoted where needed).
std::string shell_command(const std::vector<std::string>& argv);

/// The fully resolved configuration as TOML (model/scenario_io.hpp) and its SHA-256.
std::string review_scenario_toml(const Configuration& configuration);

/// The command that runs the review on a scenario from `source` ("preset:bantam + extra.toml":
/// --preset bantam --config extra.toml) at `depth` with `skipped` left out: what a certificate
/// records (and --verify compares) as its reproduction command, free of the options that change
/// no result (--threads, --out, --force, --json).
std::string review_command(const std::string& source, ReviewDepth depth, const std::set<ReviewStage>& skipped);

/// The layer that makes a configuration the robustness stage's worst case found by search
/// (`review --out` writes it; the certificate holds its text at
/// results.robustness.falsification.worst.toml).
inline constexpr const char* kReviewFalsifyLayer = "data/falsify_worst.toml";

/// The command that replays the review's worst case found by search: `sjacert simulate` on the
/// configuration from `source` (as review_command names it) with kReviewFalsifyLayer on top.
std::string review_falsify_replay(const std::string& source);

/// The certificate (see the README for every field).
nlohmann::json certificate_json(const ReviewResult& review, const ReviewProvenance& provenance);

/// Every block's statement of its sampled numbers (reports/sampled_fields.hpp), by the block's
/// JSON pointer: what the certificate carries at /verification/sampled, from each block's producer
/// (region_sampled_fields beside region_json, ...).  verify_certificate compares by the
/// recomputed certificate's; a recorded certificate that carries them must carry the same (they
/// are compared like any other field), one written before they were carried may lack them.
nlohmann::json certificate_sampled_fields();

/// What a certificate says must be recomputed: the embedded configuration and the depth.
/// Throws InputError naming `source` and the key for a document that is not a certificate
/// (also one nested more than 64 levels deep, which the comparison would walk recursively).
struct CertificateInput {
  std::string toml;
  std::string source;  ///< where the scenario was loaded from when the review ran ("preset:bantam")
  std::string recorded_sha256;
  ReviewDepth depth = ReviewDepth::Full;
  std::set<ReviewStage> skipped;  ///< stages the review skipped on request (review.skipped)
  std::string sjacert_version;  ///< of the build that wrote it
};
CertificateInput read_certificate_input(const nlohmann::json& certificate, const std::string& source);

enum class FieldRule { Exact, Tolerance, Reported };
inline constexpr std::array<std::pair<FieldRule, std::string_view>, 3> kFieldRuleNames{
    {{FieldRule::Exact, "exact"}, {FieldRule::Tolerance, "tolerance"}, {FieldRule::Reported, "reported"}}};
constexpr const auto& enum_names(FieldRule) { return kFieldRuleNames; }

struct VerificationOptions {
  /// For the sampled floating-point fields (see the file comment): |a − b| ≤ tol·max(|a|, |b|).
  double relative_tolerance = 1e-6;

  /// Refuses a tolerance that is negative or not finite (InputError naming it).
  void validate() const;
};

struct FieldDifference {
  std::string field;       ///< JSON pointer, e.g. "/results/point/dominance/epsilon"
  FieldRule rule = FieldRule::Exact;
  std::string recorded;    ///< the value in the certificate (JSON text, shortened)
  std::string recomputed;  ///< the value recomputed now
};

enum class VerificationStatus { Reproduced, Differs };
inline constexpr std::array<std::pair<VerificationStatus, std::string_view>, 2> kVerificationStatusNames{
    {{VerificationStatus::Reproduced, "reproduced"}, {VerificationStatus::Differs, "differs"}}};
constexpr const auto& enum_names(VerificationStatus) { return kVerificationStatusNames; }

struct VerificationResult {
  VerificationStatus status = VerificationStatus::Reproduced;
  std::string message;
  std::vector<FieldDifference> differences;
  long exact_fields = 0;      ///< leaves compared bit for bit
  long tolerance_fields = 0;  ///< leaves compared within the tolerance
  long reported_fields = 0;  ///< leaves of /environment (their presence and type checked)
};

/// Compares a recorded certificate with one recomputed from its scenario, and checks that the
/// recorded scenario text hashes to its recorded SHA-256 (field /scenario/sha256).
VerificationResult verify_certificate(const nlohmann::json& recorded, const nlohmann::json& recomputed,
                                      const VerificationOptions& options = {});

/// The rule for the leaf at `pointer` (the tolerance context is set by the enclosing objects:
/// see the file comment).  Exposed for tests and for the README's field list.
FieldRule field_rule(const std::string& pointer, bool in_sampled_context, const nlohmann::json& value);

}  // namespace sjacert
