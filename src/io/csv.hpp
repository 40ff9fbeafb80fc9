#pragma once
//! A strict numeric CSV reader: a header line naming columns, then rows of numbers. Every problem is
//! reported as file:line:column. Used for sensor streams and datasets alike.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace sharc::io {

struct CsvTable {
  std::string file;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;      //!< numeric cells; text columns hold NaN here
  std::vector<std::vector<std::string>> text; //!< cells of the columns read as text, per row
  std::vector<long> line_of_row;              //!< 1-based source line of each row

  //! Index of column `name`, or -1.
  [[nodiscard]] int column(const std::string& name) const noexcept;
};

struct CsvSchema {
  std::vector<std::string> required;  //!< must be present (any order)
  std::vector<std::string> optional;  //!< may be present; nothing else may
  std::vector<std::string> text_columns;  //!< read as text (e.g. a label), not as numbers
  //! Optional columns that must appear all together or not at all.
  std::vector<std::vector<std::string>> groups;
  bool allow_extra = false;
};

//! Longest line accepted [bytes]; longer means a corrupt or hostile file.
inline constexpr std::size_t kMaxCsvLine = 64 * 1024;

//! Reads and validates `path` against `schema`. Numbers must be finite. Throws InputError.
[[nodiscard]] CsvTable read_csv(const std::filesystem::path& path, const CsvSchema& schema);
//! Same, from text (`name` is used in error messages).
[[nodiscard]] CsvTable parse_csv(const std::string& text, const std::string& name, const CsvSchema& schema);

}  // namespace sharc::io
