#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/replay.hpp"

#include <gtest/gtest.h>

using namespace sharc::io;

namespace {
CsvSchema xyz() {
  CsvSchema s;
  s.required = {"x", "y"};
  s.optional = {"z"};
  s.text_columns = {};
  return s;
}
void expect_error_at(const std::string& text, const CsvSchema& schema, long line, long column,
                     const std::string& fragment) {
  try {
    (void)parse_csv(text, "f.csv", schema);
    FAIL() << "expected an error for: " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.column(), column) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("f.csv", 0), 0u) << e.what();
  }
}
}  // namespace

TEST(Csv, ReadsColumnsInAnyOrderWithCommentsAndBlankLines) {
  const auto t = parse_csv("# comment\nz,y,x\n\n3,2,1\r\n6, 5 ,4\n", "f.csv", xyz());
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.column("x"), 2);
  EXPECT_EQ(t.rows[1][static_cast<std::size_t>(t.column("y"))], 5.0);
  EXPECT_EQ(t.line_of_row[1], 5);
}

TEST(Csv, ErrorsNameLineAndColumn) {
  expect_error_at("x,y\n1,2\n1,abc\n", xyz(), 3, 3, "'abc' is not a number");
  expect_error_at("x,y\n1,2,3\n", xyz(), 2, 5, "expected 2 values");
  expect_error_at("x,q\n", xyz(), 1, 3, "unexpected column 'q'");
  expect_error_at("x,z\n1,2\n", xyz(), 1, 1, "missing required column 'y'");
  expect_error_at("x,y\n1,nan\n", xyz(), 2, 3, "not finite");
  expect_error_at("x,y\n1,\n", xyz(), 2, 3, "is not a number");
  expect_error_at("x,y\n", xyz(), 1, 0, "no data rows");
  expect_error_at("", xyz(), 0, 0, "empty file");
  expect_error_at("x,y\n" + std::string(kMaxCsvLine + 1, '1') + "\n", xyz(), 2, 1, "line longer");
}

TEST(Csv, TextColumnsAndGroups) {
  CsvSchema s;
  s.required = {"a", "label"};
  s.text_columns = {"label"};
  const auto t = parse_csv("a,label\n1,coinciding\n", "f.csv", s);
  EXPECT_EQ(t.text[0][0], "coinciding");
  const auto stream = stream_schema();
  expect_error_at("t,x,y,z,fx,fy,fz,qx,qy\n", stream, 1, 1, "must appear together");
}

TEST(Stream, TimeMustIncreaseAndQuaternionsBeUnit) {
  auto s = parse_csv("t,x,y,z,fx,fy,fz\n0,0,0,0,0,0,0\n0,0,0,0,0,0,0\n", "s.csv", stream_schema());
  EXPECT_THROW(validate_stream(s), InputError);
  s = parse_csv("t,x,y,z,fx,fy,fz,qx,qy,qz,qw\n0,0,0,0,0,0,0,0,0,0,2\n", "s.csv", stream_schema());
  EXPECT_THROW(validate_stream(s), InputError);
  s = parse_csv("t,x,y,z,fx,fy,fz,qx,qy,qz,qw\n0,0,0,0,0,0,0,0,0,0,1\n", "s.csv", stream_schema());
  EXPECT_NO_THROW(validate_stream(s));
}
