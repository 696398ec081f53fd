#pragma once
/// A plain binary encoding of numbers, strings and Eigen arrays: what the ranks of a
/// distributed run exchange (solvers/distributed.hpp) and what a shard file carries.  Values
/// are stored bit for bit (doubles as their IEEE-754 bytes), little-endian as the machine
/// holds them, so a round trip is exact; a reader checks every length and throws
/// ByteCodecError on truncated or malformed input instead of reading past the end.

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace sjacert {

class ByteCodecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ByteWriter {
 public:
  void put_u64(std::uint64_t v) { raw(&v, sizeof v); }
  void put_i64(std::int64_t v) { raw(&v, sizeof v); }
  void put_double(double v) { raw(&v, sizeof v); }
  void put_string(std::string_view s) {
    put_u64(s.size());
    bytes_.append(s);
  }
  template <typename Derived>
  void put_array(const Eigen::DenseBase<Derived>& a) {
    using Scalar = typename Derived::Scalar;
    put_i64(a.rows());
    put_i64(a.cols());
    const Eigen::Array<Scalar, Eigen::Dynamic, Eigen::Dynamic> dense = a.derived();  // column-major
    raw(dense.data(), sizeof(Scalar) * static_cast<std::size_t>(dense.size()));
  }
  const std::string& bytes() const { return bytes_; }
  std::string take() { return std::move(bytes_); }

 private:
  void raw(const void* p, std::size_t n) { bytes_.append(static_cast<const char*>(p), n); }
  std::string bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(std::string_view bytes) : bytes_(bytes) {}
  std::uint64_t get_u64() { return get<std::uint64_t>(); }
  std::int64_t get_i64() { return get<std::int64_t>(); }
  double get_double() { return get<double>(); }
  std::string get_string() {
    const std::uint64_t n = get_u64();
    need(n);
    std::string s(bytes_.substr(at_, static_cast<std::size_t>(n)));
    at_ += static_cast<std::size_t>(n);
    return s;
  }
  /// Reads an array written by put_array into `out` (a dynamic-size Eigen matrix or vector).
  template <typename Out>
  void get_array(Out& out) {
    using Scalar = typename Out::Scalar;
    const std::int64_t rows = get_i64(), cols = get_i64();
    // A vector is rows × 1 (or 0 × 0): rows × 0 would resize it to `rows` entries that the
    // input does not hold.
    if (rows < 0 || cols < 0 || (Out::ColsAtCompileTime == 1 && cols != 1 && (rows != 0 || cols != 0)) ||
        (rows != 0 && static_cast<std::uint64_t>(cols) > remaining() / sizeof(Scalar) / static_cast<std::uint64_t>(rows)))
      throw ByteCodecError("malformed array size");
    const std::size_t n = static_cast<std::size_t>(rows * cols) * sizeof(Scalar);
    need(n);
    if constexpr (Out::ColsAtCompileTime == 1) out.resize(rows);
    else out.resize(rows, cols);
    if (n) std::memcpy(static_cast<void*>(out.data()), bytes_.data() + at_, n);
    at_ += n;
  }
  std::size_t remaining() const { return bytes_.size() - at_; }
  bool done() const { return at_ == bytes_.size(); }

 private:
  template <typename T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  void need(std::uint64_t n) const {
    if (n > remaining()) throw ByteCodecError("truncated data");
  }
  std::string_view bytes_;
  std::size_t at_ = 0;
};

}  // namespace sjacert
