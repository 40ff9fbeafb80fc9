#pragma once
//! Writes a file completely or not at all: content goes to a temporary file beside the target, which is
//! renamed over it only on commit(). An uncommitted AtomicFile removes its temporary on destruction.

#include <filesystem>
#include <fstream>
#include <string>

namespace sharc::io {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  std::ofstream& stream() noexcept { return out_; }
  //! Flushes, checks for write errors and renames into place. Throws InputError on failure.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  std::ofstream out_;
  bool committed_ = false;
};

//! Convenience: writes `content` atomically to `target`.
void write_file_atomically(const std::filesystem::path& target, const std::string& content);

}  // namespace sharc::io
