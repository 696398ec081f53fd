// Replays every file given on the command line (or in the directories given) through the fuzz
// harnesses: the inputs that once crashed a fuzzer, and the seed corpus, stay regression tests.
//   replay_regressions <harness> <file or directory>...
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/harness.hpp"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s HARNESS <file or directory>... (HARNESS: a name of harness.hpp without _one)\n", argv[0]);
    return 2;
  }
  const std::string harness = argv[1];
  using Harness = int (*)(const std::uint8_t*, std::size_t);
  Harness run = nullptr;
  if (harness == "scenario_loader") run = sjacert::fuzz::scenario_loader_one;
  if (harness == "csv_readers") run = sjacert::fuzz::csv_readers_one;
  if (harness == "shard_reader") run = sjacert::fuzz::shard_reader_one;
  if (harness == "certificate_reader") run = sjacert::fuzz::certificate_reader_one;
  if (run == nullptr) {
    std::fprintf(stderr, "unknown harness '%s'\n", harness.c_str());
    return 2;
  }
  std::vector<fs::path> files;
  for (int i = 2; i < argc; ++i) {
    const fs::path p(argv[i]);
    if (fs::is_directory(p)) {
      for (const auto& entry : fs::directory_iterator(p))
        if (entry.is_regular_file()) files.push_back(entry.path());
    } else {
      files.push_back(p);
    }
  }
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string data{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    run(reinterpret_cast<const std::uint8_t*>(data.data()), data.size());
  }
  std::printf("%zu inputs replayed\n", files.size());
  return files.empty() ? 1 : 0;
}
