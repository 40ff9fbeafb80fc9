// libFuzzer target: the CSV reader (io::parse_csv) and the stream checks behind `sharc replay`.
// Contract: any input either parses or throws io::InputError; anything else (another exception, a
// crash, a sanitizer report) is a bug.
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/replay.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

namespace {

// A second schema exercising what the stream schema does not: text columns, extra columns, groups.
sharc::io::CsvSchema dataset_schema() {
  sharc::io::CsvSchema s;
  s.required = {"force_norm", "angle"};
  s.optional = {"distance", "a", "b"};
  s.text_columns = {"label"};
  s.groups = {{"a", "b"}};
  s.allow_extra = true;
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  static const sharc::io::CsvSchema stream = sharc::io::stream_schema();
  static const sharc::io::CsvSchema dataset = dataset_schema();
  try {
    const sharc::io::CsvTable t = sharc::io::parse_csv(text, "fuzz.csv", stream);
    // Invariants a caller relies on: one numeric row, one text row and one line number per row, each
    // row as wide as the header.
    if (t.rows.size() != t.line_of_row.size() || t.rows.size() != t.text.size()) __builtin_trap();
    for (const auto& r : t.rows)
      if (r.size() != t.header.size()) __builtin_trap();
    sharc::io::validate_stream(t);
  } catch (const sharc::io::InputError&) {
  }
  try {
    (void)sharc::io::parse_csv(text, "fuzz.csv", dataset);
  } catch (const sharc::io::InputError&) {
  }
  return 0;
}
