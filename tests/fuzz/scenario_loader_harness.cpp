// One input of the scenario-loader fuzzer: any text must either load or be rejected with
// InputError (never another exception, a crash or a hang), and a configuration that loads
// must be written and read back to the same text.
#include "fuzz/harness.hpp"

#include <cstdlib>
#include <cstdio>
#include <string>

#include "model/input_error.hpp"
#include "model/scenario_io.hpp"

namespace sjacert::fuzz {

int scenario_loader_one(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Configuration c;
  try {
    c = parse_configuration(text, "fuzz.toml");
  } catch (const InputError&) {
    return 0;  // rejected with a message: the expected outcome for most inputs
  }
  // Round trip: the written form loads again and writes the same text.
  const std::string once = configuration_to_toml(c);
  Configuration again;
  try {
    again = parse_configuration(once, "fuzz.toml");
  } catch (const InputError& e) {
    std::fprintf(stderr, "the written configuration does not load again: %s\n", e.what());
    std::abort();
  }
  if (configuration_to_toml(again) != once) {
    std::fprintf(stderr, "writing the configuration twice gives different texts\n");
    std::abort();
  }
  return 0;
}

}  // namespace sjacert::fuzz
