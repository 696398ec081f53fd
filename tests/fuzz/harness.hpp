#pragma once
/// Fuzz harnesses: each takes one input and returns 0; a defect aborts (or crashes, under a
/// sanitizer).  They are linked into the libFuzzer targets (fuzz_*.cpp, built with clang and
/// -DSJACERT_FUZZ=ON) and into the regression test, which replays every input kept in
/// tests/fuzz/regressions/ and the seed corpus in the normal build.

#include <cstddef>
#include <cstdint>

namespace sjacert::fuzz {

int scenario_loader_one(const std::uint8_t* data, std::size_t size);
int csv_readers_one(const std::uint8_t* data, std::size_t size);
int shard_reader_one(const std::uint8_t* data, std::size_t size);
int certificate_reader_one(const std::uint8_t* data, std::size_t size);

}  // namespace sjacert::fuzz
