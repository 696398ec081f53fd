#include <catch2/catch.hpp>

#include "model/bench_data.hpp"
#include "model/csv_table.hpp"
#include "model/flight_log.hpp"
#include "model/input_error.hpp"

using namespace sjacert;
using Catch::Matchers::Contains;

TEST_CASE("CSV tables: header names, numbers, comments, CRLF and line numbers", "[csv]") {
  const CsvTable t = parse_csv_table("# bench run 3\nv, u ,array\r\n\n1.5,-2e-1,1\r\n+3,4,2\n", "x.csv");
  REQUIRE(t.columns == std::vector<std::string>{"v", "u", "array"});
  REQUIRE(t.rows() == 2);
  CHECK(t.values(0, 1) == -0.2);
  CHECK(t.values(1, 0) == 3.0);
  CHECK(t.lines == std::vector<int>{4, 5});
  CHECK(*t.find("array") == 2);
  CHECK_FALSE(t.find("weight"));
  CHECK(t.where(1, 1) == "x.csv:5: column 'u'");
}

TEST_CASE("CSV errors name the file, the line and the column", "[csv]") {
  CHECK_THROWS_WITH(parse_csv_table("v,u\n1,abc\n", "b.csv"), "b.csv:2: column 'u': 'abc' is not a number");
  CHECK_THROWS_WITH(parse_csv_table("v,u\n1,2\n1,2,3\n", "b.csv"), "b.csv:3: expected 2 fields (as in the header), got 3");
  CHECK_THROWS_WITH(parse_csv_table("v,u\n1,nan\n", "b.csv"), "b.csv:2: column 'u': 'nan' is not a finite number");
  CHECK_THROWS_WITH(parse_csv_table("v,u\n1,\n", "b.csv"), "b.csv:2: column 'u': '' is not a number");
  CHECK_THROWS_WITH(parse_csv_table("v,v\n", "b.csv"), "b.csv:1: column 'v' appears twice in the header");
  CHECK_THROWS_WITH(parse_csv_table("# only a comment\n", "b.csv"), Contains("b.csv: empty file"));
  CHECK_THROWS_WITH(parse_csv_table("v,u\n1,2\n", "b.csv").require("array"),
                    "b.csv: missing required column 'array' (header: v, u)");
  CHECK_THROWS_WITH(read_csv_table("/nonexistent/b.csv"), "/nonexistent/b.csv: cannot open file for reading");
}

TEST_CASE("CSV values are capped as configuration values, and a NUL or control byte never cuts a message",
          "[csv]") {
  // The cap of configurations (1e12) applies to every cell; a value beyond double range is named.
  CHECK_THROWS_WITH(parse_csv_table("v,u\n1,1e308\n", "b.csv"),
                    "b.csv:2: column 'u': 1e+308 exceeds the largest accepted magnitude 1000000000000");
  CHECK_THROWS_WITH(parse_csv_table("v,u\n-2e12,1\n", "b.csv"), Contains("b.csv:2: column 'v': -2000000000000 exceeds"));
  CHECK_NOTHROW(parse_csv_table("v,u\n1e12,-1e12\n", "b.csv"));
  CHECK_THROWS_WITH(parse_csv_table("v,u\n1,1e400\n", "b.csv"), "b.csv:2: column 'u': '1e400' is outside the range of a double");
  // A NUL anywhere: the file and line, whatever follows it.
  using namespace std::string_literals;
  const std::string nul = "v,u\n1,2\n3,4\0garbage after the NUL\n"s;
  try {
    parse_csv_table(nul, "b.csv");
    FAIL("no error");
  } catch (const InputError& e) {
    const std::string what = e.what();
    CHECK(what == "b.csv:3: contains a NUL byte (at character 4): not a text CSV file");
    CHECK(what.size() == std::string(e.what()).size());  // nothing hidden behind a NUL
  }
  CHECK_THROWS_WITH(parse_csv_table("v,\0u\n"s, "b.csv"), Contains("b.csv:1: contains a NUL byte"));
  // Other control bytes quoted from the file are written \xNN: the message stays one printable line.
  CHECK_THROWS_WITH(parse_csv_table("v,u\n1,2\x01\x1b[31m\n", "b.csv"), "b.csv:2: column 'u': '2\\x01\\x1b[31m' is not a number");
  CHECK_THROWS_WITH(parse_csv_table("v,u\x7f\n1,2\n", "b.csv").require("u"),
                    "b.csv: missing required column 'u' (header: v, u\\x7f)");
}

TEST_CASE("bench data: samples per array and every kind of bad data", "[csv][bench]") {
  const std::string ok = "array,v,u\n1,2,0.5\n2,3,1\n1,4,1.5\n2,5,2\n1,6,2\n2,7,3\n";
  const BenchData d = bench_data_from_table(parse_csv_table(ok, "b.csv"), 2);
  REQUIRE(d.arrays.size() == 2);
  CHECK(d.arrays[0].size() == 3);
  CHECK(d.arrays[1][2].v == 7.0);
  CHECK(d.arrays[1][2].line == 7);
  CHECK(d.arrays[0][0].weight == 1.0);
  auto bad = [](const std::string& text, int arrays) { return bench_data_from_table(parse_csv_table(text, "b.csv"), arrays); };
  CHECK_THROWS_WITH(bad("array,v,u\n1,2,0.5\n1,0,1\n1,3,1\n", 1), "b.csv:3: column 'v': 0 must be positive (model (2) needs v > 0)");
  CHECK_THROWS_WITH(bad("array,v,u\n1,2,0.5\n3,1,1\n", 2), "b.csv:3: column 'array': 3 is not an array index (an integer from 1 to 2)");
  CHECK_THROWS_WITH(bad("array,v,u\n1.5,2,0.5\n", 2), Contains("b.csv:2: column 'array': 1.5 is not an array index"));
  CHECK_THROWS_WITH(bad("array,v,u\n0,2,0.5\n", 2), Contains("b.csv:2: column 'array': 0 is not"));
  CHECK_THROWS_WITH(bad("array,v,u\n1,2,0.5\n1,3,1\n1,4,1\n2,2,1\n2,5,1\n", 2),
                    Contains("b.csv: array 2: 2 samples (line 5, 6), at least 3 are needed"));
  CHECK_THROWS_WITH(bad("array,v,u\n1,2,0.5\n1,3,1\n1,4,1\n", 2), Contains("b.csv: array 2: 0 samples, at least 3"));
  CHECK_THROWS_WITH(bad("array,v,u,weight\n1,2,0.5,1\n1,3,1,-2\n", 1), "b.csv:3: column 'weight': -2 must be positive");
  CHECK_THROWS_WITH(bad("array,u\n1,2\n", 1), Contains("b.csv: missing required column 'v'"));
  CHECK_THROWS_WITH(bad("array,v,u\n1,2,x\n", 1), "b.csv:2: column 'u': 'x' is not a number");
  // 1/v is the regressor of (2): it is capped as every number, so v ≥ 1e-12.
  CHECK_THROWS_WITH(bad("array,v,u\n1,2,0.5\n1,1e-300,1\n1,3,1\n", 1),
                    Contains("b.csv:3: column 'v': 1e-300 is below 1e-12: 1/v, the regressor of model (2)"));
}

TEST_CASE("bench data written as CSV reads back identically", "[csv][bench]") {
  BenchData d;
  d.source = "generated";
  d.arrays = {{{1.0 / 3.0, -0.1, 1.0, 0}, {2.0, 0.7, 2.5, 0}, {9.0, 1e-17, 1.0, 0}},
              {{4.0, 3.0, 1.0, 0}, {5.0, 3.1, 1.0, 0}, {6.0, 3.2, 0.5, 0}}};
  const BenchData back = bench_data_from_table(parse_csv_table(bench_data_csv(d), "r.csv"), 2);
  for (std::size_t j = 0; j < 2; ++j)
    for (std::size_t i = 0; i < 3; ++i) {
      CHECK(back.arrays[j][i].v == d.arrays[j][i].v);
      CHECK(back.arrays[j][i].u == d.arrays[j][i].u);
      CHECK(back.arrays[j][i].weight == d.arrays[j][i].weight);
    }
}

TEST_CASE("flight logs: the simulate columns, ignoring the others; bad data named", "[csv][flight]") {
  const std::string text = "t,x1,x2,xm1,v1,v2,clipped1\n0,1,2,9,3,4,0\n0.01,1.1,2.1,9,3.1,4.1,1\n";
  const FlightLog log = flight_log_from_table(parse_csv_table(text, "f.csv"), 2, 2);
  CHECK(log.t.size() == 2);
  CHECK(log.x(1, 1) == 2.1);
  CHECK(log.v(1, 0) == 3.1);
  auto bad = [](const std::string& t, int n, int m) { return flight_log_from_table(parse_csv_table(t, "f.csv"), n, m); };
  CHECK_THROWS_WITH(bad("t,x1,v1\n0,1,3\n0,1,3\n", 1, 1), Contains("f.csv:3: column 't': t = 0 does not increase"));
  CHECK_THROWS_WITH(bad("t,x1,v1\n0,1,3\n1,1,-3\n", 1, 1), "f.csv:3: column 'v1': -3 must be positive (model (2) needs v > 0)");
  CHECK_THROWS_WITH(bad("t,x1,v1\n0,1,3\n1,1,3\n", 1, 2), Contains("f.csv: missing required column 'v2'"));
  CHECK_THROWS_WITH(bad("t,x1,v1\n0,1,3\n", 1, 1), "f.csv: 1 sample, at least 2 are needed");
  CHECK_THROWS_WITH(bad("t,x1,v1\n0,1,3\n1,1,1e-13\n", 1, 1),
                    Contains("f.csv:3: column 'v1': 1e-13 is below 1e-12: 1/v, the input of model (2)"));
}
