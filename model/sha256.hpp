#pragma once
/// SHA-256 (FIPS 180-4) of a byte string: the fingerprint of a scenario, of a shard and of each
/// array file a configuration imports.
/// None of the project's dependencies provides a hash, so the algorithm is written out here
/// (sha256.cpp, checked against the FIPS 180-4 example messages in tests/reports).

#include <string>
#include <string_view>

namespace sjacert {

/// The digest as 64 lower-case hexadecimal digits.
std::string sha256_hex(std::string_view data);

}  // namespace sjacert
