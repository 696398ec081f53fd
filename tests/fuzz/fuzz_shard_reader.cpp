// libFuzzer target for the shard reader of `sjacert merge` (see tests/fuzz/harness.hpp).
#include "fuzz/harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sjacert::fuzz::shard_reader_one(data, size);
}
