#include "model/array_file.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <matio.h>
#include <zip.h>

#include "model/input_error.hpp"
#include "model/sha256.hpp"

namespace sjacert {

namespace {

std::string lower_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

/// The bytes of a regular file within the size cap.
std::string read_bytes(const std::string& path, const std::string& where) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(where, fmt::format("{}: cannot open the file", path));
  if (!fs::is_regular_file(st)) throw InputError(where, fmt::format("{}: not a regular file", path));
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(where, fmt::format("{}: cannot read the file size", path));
  if (size > kMaxArrayFileBytes)
    throw InputError(where, fmt::format("{}: {} bytes, more than an array file may have ({})", path, size,
                                        kMaxArrayFileBytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(where, fmt::format("{}: cannot open the file", path));
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) throw InputError(where, fmt::format("{}: read error", path));
  return bytes;
}

// --- CSV ------------------------------------------------------------------------------------

Eigen::MatrixXd parse_csv(const std::string& bytes, const std::string& where) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(bytes);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<double> row;
    std::size_t at = 0;
    while (true) {
      const std::size_t comma = line.find(',', at);
      std::string field = line.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
      const auto b = field.find_first_not_of(" \t"), e = field.find_last_not_of(" \t");
      field = b == std::string::npos ? std::string() : field.substr(b, e - b + 1);
      if (!field.empty() && field[0] == '+') field.erase(0, 1);
      double v = 0.0;
      const auto [ptr, err] = std::from_chars(field.data(), field.data() + field.size(), v);
      if (field.empty() || err != std::errc() || ptr != field.data() + field.size())
        throw InputError(where, fmt::format("line {}, column {}: '{}' is not a number", number, row.size() + 1, field));
      row.push_back(v);
      if (comma == std::string::npos) break;
      at = comma + 1;
    }
    if (!rows.empty() && row.size() != rows.front().size())
      throw InputError(where, fmt::format("line {}: {} values, the first row has {}", number, row.size(),
                                          rows.front().size()));
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError(where, "no numbers");
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows.front().size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < rows[i].size(); ++j) m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j];
  return m;
}

// --- NPY ------------------------------------------------------------------------------------

/// The value of `key` in the header dictionary, as written ("'<f8'", "False", "(3, 3)").
std::string header_field(const std::string& header, const std::string& key, const std::string& where) {
  const std::string quoted = "'" + key + "'";
  const std::size_t k = header.find(quoted);
  if (k == std::string::npos) throw InputError(where, fmt::format("malformed .npy header: no {}", quoted));
  std::size_t at = header.find(':', k + quoted.size());
  if (at == std::string::npos) throw InputError(where, "malformed .npy header");
  at = header.find_first_not_of(' ', at + 1);
  if (at == std::string::npos) throw InputError(where, "malformed .npy header");
  const std::size_t end = header[at] == '(' ? header.find(')', at) + 1 : header.find_first_of(",}", at);
  if (end == std::string::npos || end == 0) throw InputError(where, "malformed .npy header");
  return header.substr(at, end - at);
}

Eigen::MatrixXd parse_npy(const std::string& bytes, const std::string& where) {
  static const char kMagic[] = "\x93NUMPY";
  if (bytes.size() < 10 || bytes.compare(0, 6, kMagic, 6) != 0) throw InputError(where, "not a .npy array (no magic)");
  const unsigned major = static_cast<unsigned char>(bytes[6]);
  std::size_t header_len = 0, offset = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8;
    offset = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) throw InputError(where, "truncated .npy header");
    for (int b = 0; b < 4; ++b) header_len |= static_cast<std::size_t>(static_cast<unsigned char>(bytes[8 + b])) << (8 * b);
    offset = 12;
  } else {
    throw InputError(where, fmt::format(".npy format version {} is not supported (1, 2, 3 are)", major));
  }
  if (offset + header_len > bytes.size()) throw InputError(where, "truncated .npy header");
  const std::string header = bytes.substr(offset, header_len);
  std::string descr = header_field(header, "descr", where);
  const std::string order = header_field(header, "fortran_order", where);
  const std::string shape = header_field(header, "shape", where);
  if (descr.size() < 4 || descr.front() != '\'' || descr.back() != '\'')
    throw InputError(where, fmt::format("unsupported dtype {}", descr));
  descr = descr.substr(1, descr.size() - 2);
  if (descr[0] == '>') throw InputError(where, fmt::format("big-endian dtype '{}' is not supported", descr));
  const std::string type = descr.substr(1);
  const bool fortran = order == "True";
  if (!fortran && order != "False") throw InputError(where, "malformed .npy header: fortran_order");
  // shape "(r, c)", "(k,)", "()"
  std::vector<std::int64_t> dims;
  for (std::size_t at = 1; at < shape.size() - 1;) {
    const std::size_t comma = shape.find(',', at);
    std::string d = shape.substr(at, comma == std::string::npos ? shape.size() - 1 - at : comma - at);
    d.erase(std::remove(d.begin(), d.end(), ' '), d.end());
    if (!d.empty()) {
      std::int64_t v = 0;
      const auto [ptr, err] = std::from_chars(d.data(), d.data() + d.size(), v);
      if (err != std::errc() || ptr != d.data() + d.size() || v < 0) throw InputError(where, "malformed .npy shape " + shape);
      dims.push_back(v);
    }
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  if (dims.size() > 2) throw InputError(where, fmt::format("{} dimensions, at most 2 are supported", dims.size()));
  const std::int64_t rows = dims.empty() ? 1 : dims[0], cols = dims.size() == 2 ? dims[1] : 1;
  const std::size_t item = type == "f8" || type == "i8" ? 8 : type == "f4" || type == "i4" ? 4 : type == "i2" ? 2
                           : type == "i1" || type == "u1"                                  ? 1
                                                                                            : 0;
  if (item == 0) throw InputError(where, fmt::format("unsupported dtype '{}' (float64/32, int64/32/16/8, uint8 are)", descr));
  const std::size_t data = offset + header_len;
  const auto count = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  if (cols != 0 && static_cast<std::size_t>(rows) > (bytes.size() / item) / static_cast<std::size_t>(cols))
    throw InputError(where, "the data is shorter than the shape says");
  if (bytes.size() - data != count * item)
    throw InputError(where, fmt::format("{} bytes of data for a {}x{} array of {}-byte items", bytes.size() - data, rows,
                                        cols, item));
  Eigen::MatrixXd m(rows, cols);
  for (std::size_t k = 0; k < count; ++k) {
    const char* p = bytes.data() + data + k * item;
    double v = 0.0;
    if (type == "f8") { double x; std::memcpy(&x, p, 8); v = x; }
    else if (type == "f4") { float x; std::memcpy(&x, p, 4); v = x; }
    else if (type == "i8") { std::int64_t x; std::memcpy(&x, p, 8); v = static_cast<double>(x); }
    else if (type == "i4") { std::int32_t x; std::memcpy(&x, p, 4); v = x; }
    else if (type == "i2") { std::int16_t x; std::memcpy(&x, p, 2); v = x; }
    else if (type == "i1") { std::int8_t x; std::memcpy(&x, p, 1); v = x; }
    else { std::uint8_t x; std::memcpy(&x, p, 1); v = x; }
    const auto r = static_cast<Eigen::Index>(fortran ? k % static_cast<std::size_t>(rows) : k / static_cast<std::size_t>(cols));
    const auto c = static_cast<Eigen::Index>(fortran ? k / static_cast<std::size_t>(rows) : k % static_cast<std::size_t>(cols));
    m(r, c) = v;
  }
  return m;
}

// --- NPZ ------------------------------------------------------------------------------------

Eigen::MatrixXd parse_npz(const std::string& bytes, const std::string& name, const std::string& where) {
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* source = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &error);
  if (!source) throw InputError(where, "cannot read the zip container");
  zip_t* archive = zip_open_from_source(source, ZIP_RDONLY, &error);
  if (!archive) {
    zip_source_free(source);
    const std::string why = zip_error_strerror(&error);
    zip_error_fini(&error);
    throw InputError(where, "not a .npz archive (" + why + ")");
  }
  zip_error_fini(&error);
  const std::unique_ptr<zip_t, int (*)(zip_t*)> guard(archive, zip_close);
  std::vector<std::string> members;
  for (zip_int64_t i = 0; i < zip_get_num_entries(archive, 0); ++i)
    if (const char* n = zip_get_name(archive, static_cast<zip_uint64_t>(i), 0)) members.push_back(n);
  std::string member = name + ".npy";
  if (name.empty()) {
    if (members.size() != 1)
      throw InputError(where, fmt::format("the archive holds {} arrays: name one ({})", members.size(), fmt::join(members, ", ")));
    member = members.front();
  }
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_stat(archive, member.c_str(), 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE)) {
    std::vector<std::string> names;
    for (std::string m : members) names.push_back(m.size() > 4 && m.ends_with(".npy") ? m.substr(0, m.size() - 4) : m);
    throw InputError(where, fmt::format("no array '{}' (the archive holds {})", name, fmt::join(names, ", ")));
  }
  if (st.size > kMaxArrayFileBytes) throw InputError(where, fmt::format("array '{}' is {} bytes uncompressed", name, st.size));
  zip_file_t* file = zip_fopen(archive, member.c_str(), 0);
  if (!file) throw InputError(where, fmt::format("cannot read array '{}' of the archive", name));
  std::string data(static_cast<std::size_t>(st.size), '\0');
  const zip_int64_t got = zip_fread(file, data.data(), st.size);
  zip_fclose(file);
  if (got != static_cast<zip_int64_t>(st.size)) throw InputError(where, fmt::format("cannot read array '{}' of the archive", name));
  return parse_npy(data, where);
}

// --- MAT ------------------------------------------------------------------------------------

Eigen::MatrixXd read_mat(const std::string& path, const std::string& name, const std::string& where) {
  mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (!mat) throw InputError(where, "not a MAT-file (matio cannot open it)");
  const std::unique_ptr<mat_t, int (*)(mat_t*)> guard(mat, Mat_Close);
  std::string variable = name;
  if (variable.empty()) {
    std::vector<std::string> names;
    while (matvar_t* info = Mat_VarReadNextInfo(mat)) {
      if (info->name) names.emplace_back(info->name);
      Mat_VarFree(info);
    }
    if (names.size() != 1)
      throw InputError(where, fmt::format("the file holds {} variables: name one ({})", names.size(), fmt::join(names, ", ")));
    variable = names.front();
  }
  matvar_t* var = Mat_VarRead(mat, variable.c_str());
  if (!var) throw InputError(where, fmt::format("no variable '{}'", variable));
  const std::unique_ptr<matvar_t, void (*)(matvar_t*)> vguard(var, Mat_VarFree);
  if (var->isComplex) throw InputError(where, fmt::format("variable '{}' is complex", variable));
  if (var->rank > 2) throw InputError(where, fmt::format("variable '{}' has {} dimensions, at most 2 are supported", variable, var->rank));
  const auto rows = static_cast<Eigen::Index>(var->dims[0]), cols = static_cast<Eigen::Index>(var->rank > 1 ? var->dims[1] : 1);
  Eigen::MatrixXd m(rows, cols);
  const std::size_t count = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  if (count > 0 && !var->data) throw InputError(where, fmt::format("variable '{}' has no data", variable));
  auto copy = [&](auto* p) {
    for (std::size_t k = 0; k < count; ++k)  // column-major, as MATLAB stores it
      m(static_cast<Eigen::Index>(k % static_cast<std::size_t>(rows)), static_cast<Eigen::Index>(k / static_cast<std::size_t>(rows))) =
          static_cast<double>(p[k]);
  };
  switch (var->class_type) {
    case MAT_C_DOUBLE: copy(static_cast<const double*>(var->data)); break;
    case MAT_C_SINGLE: copy(static_cast<const float*>(var->data)); break;
    case MAT_C_INT64: copy(static_cast<const std::int64_t*>(var->data)); break;
    case MAT_C_INT32: copy(static_cast<const std::int32_t*>(var->data)); break;
    case MAT_C_INT16: copy(static_cast<const std::int16_t*>(var->data)); break;
    case MAT_C_INT8: copy(static_cast<const std::int8_t*>(var->data)); break;
    case MAT_C_UINT8: copy(static_cast<const std::uint8_t*>(var->data)); break;
    default: throw InputError(where, fmt::format("variable '{}' is not a real numeric array", variable));
  }
  return m;
}

}  // namespace

ArrayFile read_array_file(const std::string& path, const std::string& name, const std::string& where) {
  ArrayFile out;
  const std::string ext = lower_extension(path);
  const std::string bytes = read_bytes(path, where);
  out.sha256 = sha256_hex(bytes);
  const std::string here = name.empty() ? fmt::format("{}: {}", where, path) : fmt::format("{}: {}, array '{}'", where, path, name);
  if (ext == ".csv" || ext == ".txt") {
    if (!name.empty()) throw InputError(here, "a CSV file holds one array: leave out the name");
    out.format = "csv";
    out.values = parse_csv(bytes, here);
  } else if (ext == ".npy") {
    if (!name.empty()) throw InputError(here, "a .npy file holds one array: leave out the name");
    out.format = "npy";
    out.values = parse_npy(bytes, here);
  } else if (ext == ".npz") {
    out.format = "npz";
    out.values = parse_npz(bytes, name, here);
  } else if (ext == ".mat") {
    out.format = "mat";
    out.values = read_mat(path, name, here);
  } else {
    throw InputError(here, fmt::format("unknown array file type '{}' (.csv, .txt, .npy, .npz or .mat)", ext));
  }
  return out;
}

}  // namespace sjacert
