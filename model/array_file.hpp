#pragma once
/// Numeric arrays from the files a configuration references instead of writing a matrix out,
/// e.g. `plant.A = { file = "plant.npz", name = "A" }` (model/toml_reader.cpp):
///
///   .csv, .txt  rows of comma-separated numbers ('#' starts a comment line); one array, no name
///   .npy        one NumPy array (format versions 1–3): little-endian or byte-order-free float64,
///               float32, int64, int32, int16, int8, uint8; C or Fortran order; 0, 1 or 2 dims
///   .npz        a zip of .npy members (np.savez, np.savez_compressed); `name` selects
///               "<name>.npy" (libzip)
///   .mat        a MATLAB MAT-file, v4, v5 or v7.3 (matio); `name` selects the variable (it may be
///               omitted when the file holds exactly one); real numeric, at most 2 dims
///
/// A 1-D array reads as a column.  The file's SHA-256 is returned with the values, so that a
/// certificate can record exactly which file it was computed from.  Bad input (an unreadable
/// or non-regular file, one above kMaxArrayFileBytes, an unknown format, a missing array, an
/// unsupported type, a malformed file) throws InputError "<where>: <file>[, array '<name>']:
/// <what>".  Finiteness and sizes are the caller's to check (it knows the key).

#include <cstdint>
#include <string>

#include <Eigen/Dense>

namespace sjacert {

/// Array files above this size are refused (a model matrix is a few kB; this only stops
/// a reference to a huge or endless file).
inline constexpr std::uintmax_t kMaxArrayFileBytes = 256u << 20;

struct ArrayFile {
  Eigen::MatrixXd values;  ///< 1-D arrays as one column
  std::string format;      ///< "csv", "npy", "npz", "mat"
  std::string sha256;      ///< of the whole file
};

/// One array a configuration took from a file (the certificate records them).
struct ArrayImport {
  std::string key;     ///< the configuration key, e.g. "plant.A"
  std::string file;    ///< as written in the configuration
  std::string path;    ///< as opened (relative to the configuration file's directory)
  std::string name;    ///< the array's name in the file ("" for a one-array file)
  std::string format;  ///< csv, npy, npz, mat
  std::string sha256;  ///< of the file
};

/// Reads array `name` (empty: the only one) of `path`; `where` prefixes every message.
ArrayFile read_array_file(const std::string& path, const std::string& name, const std::string& where);

}  // namespace sjacert
