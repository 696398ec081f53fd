#pragma once
/// Typed reading of layered TOML documents against a schema, for the configuration reader.
///
/// Layers.  A configuration may come from several documents (a preset, then files given on
/// the command line); a key is looked up from the last layer to the first, so a later
/// document overrides single keys of an earlier one (tables merge key by key).
///
/// Schema.  Every key the reader is asked for — read, or only `declare`d — belongs to the
/// schema.  `reject_unknown_keys()` then rejects the first key of any layer that is not in
/// it, naming file, line and key and suggesting the nearest schema key (edit distance), so a
/// mistyped key is an error, never a silently ignored value.
///
/// Errors are InputError with one line: "<file>:<line>: <key>: <what>" (the line of the
/// offending value when there is one, else the file of the last layer).
///
/// Internal to model/ (it exposes toml++ types); not installed.

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <toml++/toml.h>

#include "model/array_file.hpp"
#include "model/edit_distance.hpp"
#include "model/enum_names.hpp"

namespace sjacert {

class TomlReader {
 public:
  struct Layer {
    std::string source;  ///< file name or "preset:NAME"
    toml::table root;
  };
  explicit TomlReader(std::vector<Layer> layers);

  /// Parses one document; a syntax error is InputError "<source>:<line>:<col>: malformed TOML: …".
  /// An integer beyond 64 bits is "<source>:<line>: <key>: <value> is outside the range of a
  /// TOML integer [...]" instead.
  static Layer parse(std::string_view text, std::string source);
  /// The dotted key whose value is at (line, column) of `text` (1-based), found from the table
  /// headers and `key =` assignments before it; "" when there is none.
  static std::string key_at(std::string_view text, std::size_t line, std::size_t column);

  bool has(const std::string& key) const;
  /// Adds keys to the schema without reading them (keys of a disabled section, say).
  void declare(std::initializer_list<std::string> keys) const;

  double number(const std::string& key) const;
  double number(const std::string& key, double fallback) const;
  double positive(const std::string& key) const;
  double positive(const std::string& key, double fallback) const;
  /// An integer within [min, max] (TOML integers are 64-bit).
  std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t min, std::int64_t max) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  /// An array of strings (empty when absent).
  std::vector<std::string> strings(const std::string& key) const;

  template <NamedEnum E>
  E enumeration(const std::string& key, E fallback) const {
    if (!has(key)) {
      declare({key});
      return fallback;
    }
    const std::string name = string(key, "");
    if (const auto v = enum_from_string<E>(name)) return *v;
    fail(key, "unknown value '" + name + "' (expected " + enum_choices<E>() + ")");
  }

  /// An array of exactly `size` integers, each within [min, max] (a float such as 1.0 is not
  /// an integer).
  std::vector<std::int64_t> integers(const std::string& key, Eigen::Index size, std::int64_t min,
                                     std::int64_t max) const;
  /// A vector of exactly `size` numbers (size < 0: any non-empty length).
  Eigen::VectorXd vector(const std::string& key, Eigen::Index size) const;
  /// A vector, or one number broadcast to `size` entries.
  Eigen::VectorXd vector_or_scalar(const std::string& key, Eigen::Index size) const;
  /// An array of rows; rows/cols < 0: any.  Or a reference to an array file,
  /// `{ file = "plant.npz", name = "A" }` (model/array_file.hpp; the path relative to the file
  /// that holds the reference), recorded in imports().
  Eigen::MatrixXd matrix(const std::string& key, Eigen::Index rows, Eigen::Index cols) const;

  /// The array files read for matrix() and vector(), in the order read.
  const std::vector<ArrayImport>& imports() const { return imports_; }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  /// "<file>:<line>" of the value of `key` (an index suffix "[2]" is ignored), or the last
  /// layer's source when the key is absent.
  std::string where(const std::string& key) const;
  /// The index of the layer that provides `key` (the last one that has it), if any.
  std::optional<std::size_t> layer_of(const std::string& key) const;
  /// The source of the layer that provides `key` (file names only, no line).
  std::string source_of(const std::string& key) const;

  /// Throws for the first key or table, in any layer, that is not part of the schema.
  void reject_unknown_keys() const;

  /// Every source, in layer order, joined with " + ".
  std::string sources() const;
  const std::vector<Layer>& layers() const { return layers_; }

 private:
  /// The node of `key` in the last layer that has it, with that layer's index.
  std::pair<const toml::node*, std::size_t> find(const std::string& key) const;
  double to_number(const toml::node& node, const std::string& key) const;
  /// The array of a file reference (a table with `file` and optional `name`) of `key`.
  Eigen::MatrixXd imported(const toml::table& ref, std::size_t layer, const std::string& key) const;
  Eigen::VectorXd to_vector(const toml::node& node, const std::string& key, Eigen::Index size) const;

  std::vector<Layer> layers_;
  mutable std::set<std::string> schema_;
  mutable std::vector<ArrayImport> imports_;
};

}  // namespace sjacert
