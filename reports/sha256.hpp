#pragma once
/// SHA-256 (FIPS 180-4) of a byte string, for the scenario fingerprint of a review certificate.
/// The digest comes from OpenSSL's EVP interface (libcrypto); the header exposes no OpenSSL type.

#include <string>
#include <string_view>

namespace sjacert {

/// The digest as 64 lower-case hexadecimal digits.
std::string sha256_hex(std::string_view data);

}  // namespace sjacert
