#pragma once
//! Errors in files and command-line input, with the place they were found.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>

namespace sharc::io {

//! A problem in an input file. `what()` reads "file:line:column: message" (line/column omitted when
//! unknown, 1-based otherwise). Adapters print it and exit with code 2.
class InputError : public std::runtime_error {
 public:
  //! `field`: the configuration value the message is about ("safety.force_limit"), if any.
  InputError(const std::string& file, long line, long column, const std::string& message, std::string field = {})
      : std::runtime_error(format(file, line, column, message)),
        file_(file), line_(line), column_(column), message_(message), field_(std::move(field)) {}
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] long line() const noexcept { return line_; }
  [[nodiscard]] long column() const noexcept { return column_; }
  //! The message without the location.
  [[nodiscard]] const std::string& message() const noexcept { return message_; }
  //! The dotted name of the configuration value at fault; empty when the error is not about one.
  [[nodiscard]] const std::string& field() const noexcept { return field_; }

 private:
  static std::string format(const std::string& file, long line, long column, const std::string& m) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    if (line > 0 && column > 0) s += ":" + std::to_string(column);
    return s + ": " + m;
  }
  std::string file_;
  long line_;
  long column_;
  std::string message_;
  std::string field_;
};

//! The whole of a text file. InputError ("is a directory", "cannot open for reading", "read error")
//! naming the file: a directory opens and reads as empty on Linux, which would pass for an empty file.
[[nodiscard]] std::string read_text_file(const std::filesystem::path& path);

}  // namespace sharc::io
