// One input of the certificate-reader fuzzer (what `sjacert review --verify` reads before it
// reruns the review): any text must parse as JSON or be refused, and a document must be read as
// a certificate (its embedded configuration loaded) or refused with InputError — never another
// exception, a crash or a hang.  The comparison of `--verify` must hold for any certificate it
// reads: one compared with itself differs at most in /scenario/sha256 (when its scenario text
// does not hash to it), and one with an injected field differs.
#include "fuzz/harness.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "reports/certificate.hpp"

namespace sjacert::fuzz {

int certificate_reader_one(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded()) return 0;
  try {
    (void)read_certificate_input(doc, "fuzz.json");
  } catch (const InputError&) {
    return 0;  // --verify stops here, before any comparison
  }
  try {
    (void)parse_configuration(doc["scenario"]["toml"].get<std::string>(), "fuzz.json: scenario.toml");
  } catch (const InputError&) {
  }
  const VerificationResult self = verify_certificate(doc, doc);
  for (const FieldDifference& d : self.differences)
    if (d.field != "/scenario/sha256") {
      std::fprintf(stderr, "a document compared with itself differs at %s\n", d.field.c_str());
      std::abort();
    }
  if (!doc.contains("fuzz_injected")) {
    nlohmann::json other = doc;
    other["fuzz_injected"] = true;  // a field the recomputed document lacks: a difference
    if (verify_certificate(other, doc).status != VerificationStatus::Differs) {
      std::fprintf(stderr, "an injected field verifies\n");
      std::abort();
    }
  }
  return 0;
}

}  // namespace sjacert::fuzz
