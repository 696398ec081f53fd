// libFuzzer target for the certificate reader of `sjacert review --verify` (see
// tests/fuzz/harness.hpp).
#include "fuzz/harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sjacert::fuzz::certificate_reader_one(data, size);
}
