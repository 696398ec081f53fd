// Array files a configuration references: each format written here by its own rules (the NPY
// header by the NumPy format specification, the MAT-file by matio's writer, the zip by libzip),
// read back by model/array_file, and referenced from a TOML configuration.
#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <matio.h>
#include <zip.h>

#include "model/array_file.hpp"
#include "model/configuration.hpp"
#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "model/sha256.hpp"

using namespace sjacert;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "sjacert_test_array_file";
  fs::create_directories(d);
  return d / name;
}

void write(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

/// A .npy file (format 1.0) of `count` items of `item` bytes from `data`, with the header the
/// NumPy format specification describes: magic, version, little-endian header length, the
/// dictionary padded with spaces and a newline to a multiple of 64 bytes.
std::string npy(const std::string& descr, bool fortran, const std::string& shape, const void* data, std::size_t bytes) {
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': " + shape + ", }";
  std::size_t total = 10 + dict.size() + 1;
  dict += std::string((64 - total % 64) % 64, ' ') + "\n";
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(dict.size() & 0xff);
  out += static_cast<char>(dict.size() >> 8);
  out += dict;
  out.append(static_cast<const char*>(data), bytes);
  return out;
}

const Eigen::MatrixXd kM = (Eigen::MatrixXd(2, 3) << 1.5, -2.0, 3.25, 4.0, 5e-3, -6e7).finished();

}  // namespace

TEST_CASE("npy: C and Fortran order, float64, float32, int64, 1-D", "[model][array_file]") {
  double c_order[6], f_order[6];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) {
      c_order[i * 3 + j] = kM(i, j);
      f_order[j * 2 + i] = kM(i, j);
    }
  write(scratch("c.npy"), npy("<f8", false, "(2, 3)", c_order, sizeof c_order));
  write(scratch("f.npy"), npy("<f8", true, "(2, 3)", f_order, sizeof f_order));
  CHECK(read_array_file(scratch("c.npy").string(), "", "t").values == kM);
  CHECK(read_array_file(scratch("f.npy").string(), "", "t").values == kM);
  const float f32[3] = {1.0f, 0.5f, -2.0f};
  write(scratch("v32.npy"), npy("<f4", false, "(3,)", f32, sizeof f32));
  const ArrayFile v = read_array_file(scratch("v32.npy").string(), "", "t");
  REQUIRE(v.values.rows() == 3);
  REQUIRE(v.values.cols() == 1);
  CHECK(v.values(1, 0) == 0.5);
  const std::int64_t i64[2] = {7, -9};
  write(scratch("i.npy"), npy("<i8", false, "(1, 2)", i64, sizeof i64));
  CHECK(read_array_file(scratch("i.npy").string(), "", "t").values == (Eigen::MatrixXd(1, 2) << 7, -9).finished());
  // The recorded hash is that of the whole file.
  std::ifstream in(scratch("c.npy"), std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  CHECK(read_array_file(scratch("c.npy").string(), "", "t").sha256 == sha256_hex(bytes));
  CHECK(read_array_file(scratch("c.npy").string(), "", "t").format == "npy");
}

TEST_CASE("npy: what it cannot read is bad input that names the file", "[model][array_file]") {
  const double d[8] = {};
  write(scratch("big.npy"), npy(">f8", false, "(2, 3)", d, 48));
  write(scratch("cube.npy"), npy("<f8", false, "(2, 2, 2)", d, 64));
  write(scratch("short.npy"), npy("<f8", false, "(2, 3)", d, 40));
  write(scratch("complex.npy"), npy("<c16", false, "(1,)", d, 16));
  write(scratch("junk.npy"), "not an array");
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(read_array_file(scratch("big.npy").string(), "", "cfg:3: plant.A"), Contains("big-endian"));
  CHECK_THROWS_WITH(read_array_file(scratch("cube.npy").string(), "", "t"), Contains("3 dimensions"));
  CHECK_THROWS_WITH(read_array_file(scratch("short.npy").string(), "", "t"), Contains("40 bytes of data"));
  CHECK_THROWS_WITH(read_array_file(scratch("complex.npy").string(), "", "t"), Contains("unsupported dtype"));
  CHECK_THROWS_WITH(read_array_file(scratch("junk.npy").string(), "", "cfg:3: plant.A"),
                    Contains("cfg:3: plant.A: ") && Contains("junk.npy: not a .npy array"));
  CHECK_THROWS_WITH(read_array_file(scratch("c.npy").string(), "A", "t"), Contains("leave out the name"));
  CHECK_THROWS_WITH(read_array_file(scratch("none.npy").string(), "", "t"), Contains("cannot open"));
  fs::remove(scratch("x.xlsx"));
  CHECK_THROWS_WITH(read_array_file(scratch("x.xlsx").string(), "", "t"), Contains("cannot open"));
  write(scratch("x.xlsx"), "a");
  CHECK_THROWS_WITH(read_array_file(scratch("x.xlsx").string(), "", "t"), Contains("unknown array file type '.xlsx'"));
  CHECK_THROWS_WITH(read_array_file("/dev/zero", "", "t"), Contains("not a regular file"));
}

TEST_CASE("npz: arrays chosen by name from a zip of .npy members", "[model][array_file]") {
  double c_order[6];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) c_order[i * 3 + j] = kM(i, j);
  const std::string a = npy("<f8", false, "(2, 3)", c_order, sizeof c_order);
  const double b[2] = {3.0, 4.0};
  const std::string bb = npy("<f8", false, "(2,)", b, sizeof b);
  int error = 0;
  fs::remove(scratch("m.npz"));
  zip_t* z = zip_open(scratch("m.npz").c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  REQUIRE(z);
  REQUIRE(zip_file_add(z, "A.npy", zip_source_buffer(z, a.data(), a.size(), 0), 0) >= 0);
  REQUIRE(zip_file_add(z, "B.npy", zip_source_buffer(z, bb.data(), bb.size(), 0), 0) >= 0);
  REQUIRE(zip_close(z) == 0);
  CHECK(read_array_file(scratch("m.npz").string(), "A", "t").values == kM);
  CHECK(read_array_file(scratch("m.npz").string(), "B", "t").values == Eigen::Vector2d(3.0, 4.0));
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(read_array_file(scratch("m.npz").string(), "C", "t"),
                    Contains("array 'C'") && Contains("no array 'C' (the archive holds A, B)"));
  CHECK_THROWS_WITH(read_array_file(scratch("m.npz").string(), "", "t"), Contains("holds 2 arrays: name one"));
}

TEST_CASE("mat: a variable of a MAT-file written by matio", "[model][array_file]") {
  const fs::path p = scratch("m.mat");
  fs::remove(p);
  mat_t* mat = Mat_CreateVer(p.c_str(), nullptr, MAT_FT_MAT5);
  REQUIRE(mat);
  double col_major[6];
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 2; ++i) col_major[j * 2 + i] = kM(i, j);
  size_t dims[2] = {2, 3};
  matvar_t* v = Mat_VarCreate("K", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, col_major, 0);
  REQUIRE(v);
  REQUIRE(Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE) == 0);
  Mat_VarFree(v);
  Mat_Close(mat);
  CHECK(read_array_file(p.string(), "K", "t").values == kM);
  CHECK(read_array_file(p.string(), "", "t").values == kM);  // the only variable
  CHECK_THROWS_WITH(read_array_file(p.string(), "Q", "t"), Catch::Matchers::Contains("no variable 'Q'"));
}

TEST_CASE("csv: rows of numbers", "[model][array_file]") {
  write(scratch("m.csv"), "# a comment\n1.5, -2, 3.25\n4,5e-3,-6e7\r\n");
  CHECK(read_array_file(scratch("m.csv").string(), "", "t").values == kM);
  write(scratch("bad.csv"), "1,2\n3,x\n");
  CHECK_THROWS_WITH(read_array_file(scratch("bad.csv").string(), "", "t"), Catch::Matchers::Contains("line 2, column 2: 'x'"));
  write(scratch("ragged.csv"), "1,2\n3\n");
  CHECK_THROWS_WITH(read_array_file(scratch("ragged.csv").string(), "", "t"), Catch::Matchers::Contains("line 2: 1 values"));
}

TEST_CASE("a configuration takes matrices from files, relative to itself, and records them", "[model][array_file]") {
  write(scratch("A.csv"), "-2, 0.5\n0, -3\n");
  const fs::path cfg = scratch("plant.toml");
  write(cfg, R"([scenario]
name = "from files"
[plant]
A = { file = "A.csv" }
B = { file = "m.npz", name = "A" }
[sja]
theta1_hat = [10, 11, 12]
theta2_hat = [5, 5, 5]
[reference]
A_m = [[-2.0, 0.0], [0.0, -3.0]]
B_m = { file = "m.npz", name = "B" }
[gains]
k_s = 1.0
beta = 1.0
gamma = 1.0
[initial]
x0 = [0.0, 0.0]
)");
  const Configuration c = load_configuration("", {cfg.string()});
  CHECK(c.scenario.A == (Eigen::MatrixXd(2, 2) << -2, 0.5, 0, -3).finished());
  CHECK(c.scenario.B == kM);
  CHECK(c.scenario.reference.B_m == Eigen::Vector2d(3.0, 4.0));
  REQUIRE(c.imports.size() == 3);
  CHECK(c.imports[1].key == "plant.B");
  CHECK(c.imports[1].name == "A");
  CHECK(c.imports[1].format == "npz");
  CHECK(c.imports[1].sha256.size() == 64);
  // Sizes and values are checked as for written matrices, naming the file and the array.
  write(scratch("wrong.toml"), "[plant]\nA = { file = \"m.npz\", name = \"A\" }\n");
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(load_configuration("", {cfg.string(), scratch("wrong.toml").string()}),
                    Contains("wrong.toml:2 (m.npz, array 'A'): plant.A: must be square, got 2"));
  write(scratch("wrong_b.toml"), "[reference]\nB_m = { file = \"m.npz\", name = \"A\" }\n");
  CHECK_THROWS_WITH(load_configuration("", {cfg.string(), scratch("wrong_b.toml").string()}),
                    Contains("wrong_b.toml:2 (m.npz, array 'A'): reference.B_m: expected a vector, got 2x3"));
  write(scratch("nan.csv"), "1, nan\n0, 1\n");
  write(scratch("nan.toml"), "[plant]\nA = { file = \"nan.csv\" }\n");
  CHECK_THROWS_WITH(load_configuration("", {cfg.string(), scratch("nan.toml").string()}),
                    Contains("nan.toml:2 (nan.csv): plant.A: entry (0, 1) is not finite"));
  write(scratch("key.toml"), "[plant]\nA = { file = \"A.csv\", nam = \"A\" }\n");
  CHECK_THROWS_WITH(load_configuration("", {cfg.string(), scratch("key.toml").string()}), Contains("plant.A.nam"));
}
