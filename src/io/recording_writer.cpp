#include "io/recording_writer.hpp"

#include "io/atomic_file.hpp"
#include "io/error.hpp"

#include <chrono>
#include <fcntl.h>
#include <unistd.h>

namespace sharc::io {

namespace {
// Durability of a completed step: its bytes, then the directory entry of its new name.
void sync_file(std::FILE* f) { ::fsync(::fileno(f)); }
void sync_dir(const std::filesystem::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}
}  // namespace

RecordingWriter::RecordingWriter(std::filesystem::path dir, RecordingInfo info, std::size_t capacity, bool threaded)
    : dir_(std::move(dir)), info_(std::move(info)), queue_(capacity) {
  if (info_.labels.empty()) throw InputError(dir_.string(), 0, 0, "a recording needs its class list");
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec || !std::filesystem::is_directory(dir_))
    throw InputError(dir_.string(), 0, 0, "cannot create the recording directory: " + ec.message());
  if (std::filesystem::exists(dir_ / kRecordingManifest))
    throw InputError(dir_.string(), 0, 0, "already holds a recording: choose a new directory");
  write_file_atomically(dir_ / kRecordingManifest, manifest_text(info_, {}));
  line_.resize(kMaxRecordingLine);
  if (threaded) thread_ = std::thread([this] { run(); });
}

RecordingWriter::~RecordingWriter() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  else drain();
  discard_open();
}

bool RecordingWriter::push_row(const RecordingRow& row) noexcept {
  // One slot stays free for end_step().
  if (queue_.free_slots() < 2) return false;
  Item item;
  item.kind = Item::Kind::Row;
  item.step = static_cast<int>(row[RecordingColumn::step]);
  item.row = row;
  if (!queue_.push(item)) return false;
  pushed_.store(pushed_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);  // one producer
  return true;
}

void RecordingWriter::end_step(int step, bool keep, std::uint64_t cycles, std::uint64_t dropped) noexcept {
  Item item;
  item.kind = keep ? Item::Kind::Commit : Item::Kind::Discard;
  item.step = step;
  item.cycles = cycles;
  item.dropped = dropped;
  // Full only if two steps end with no row between them: the writer then discards the open step when
  // a row of another step arrives (a step it cannot vouch for is not kept).
  if (queue_.push(item)) pushed_.store(pushed_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
}

std::string RecordingWriter::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

std::vector<StepSummary> RecordingWriter::steps() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return steps_;
}

bool RecordingWriter::flush(double timeout_s) {
  const std::uint64_t target = pushed_.load();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (processed_.load() < target) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

void RecordingWriter::fail(const std::string& message) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (error_.empty()) error_ = message;
}

void RecordingWriter::drain() {
  Item item;
  while (queue_.pop(item)) process(item);
}

void RecordingWriter::run() {
  Item item;
  for (;;) {
    if (!queue_.pop(item)) {
      if (stop_.load()) {
        if (!queue_.pop(item)) return;  // drained
      } else {
        // Polling, not a wake-up from the loop: the loop never makes a system call for the writer.
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        continue;
      }
    }
    process(item);
  }
}

void RecordingWriter::process(const Item& item) {
  {
    switch (item.kind) {
      case Item::Kind::Row:
        if (open_step_ >= 0 && item.step != open_step_) discard_open();  // its end was lost
        write_row(item.row);
        break;
      case Item::Kind::Commit:
        if (item.step == open_step_) close_step(item);
        else discard_open();
        break;
      case Item::Kind::Discard:
        discard_open();
        break;
    }
    processed_.fetch_add(1, std::memory_order_release);
  }
}

void RecordingWriter::write_row(const RecordingRow& row) {
  if (!error().empty()) return;
  const int step = static_cast<int>(row[RecordingColumn::step]);
  if (file_ == nullptr) {
    const std::filesystem::path part = dir_ / (step_file_name(step) + ".part");
    file_ = std::fopen(part.c_str(), "wb");
    if (file_ == nullptr) {
      fail(part.string() + ": cannot open for writing");
      return;
    }
    const std::string header = recording_header();
    std::fwrite(header.data(), 1, header.size(), file_);
    open_step_ = step;
    open_rows_ = 0;
    first_cycle_ = static_cast<std::uint64_t>(row[RecordingColumn::cycle]);
    const auto label = static_cast<std::size_t>(row[RecordingColumn::label]);
    first_label_ = label < info_.labels.size() ? info_.labels[label] : std::string();
  }
  const std::size_t n = format_row(row, info_.labels, line_.data());
  if (std::fwrite(line_.data(), 1, n, file_) != n) {
    fail((dir_ / (step_file_name(step) + ".part")).string() + ": write failed (disk full?)");
    discard_open();
    return;
  }
  ++open_rows_;
  last_cycle_ = static_cast<std::uint64_t>(row[RecordingColumn::cycle]);
  rows_written_.fetch_add(1);
}

void RecordingWriter::close_step(const Item& end) {
  if (file_ == nullptr) return;
  const std::string name = step_file_name(open_step_);
  const std::filesystem::path part = dir_ / (name + ".part");
  const bool ok = std::fflush(file_) == 0;
  sync_file(file_);
  std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  if (ok) std::filesystem::rename(part, dir_ / name, ec);
  if (!ok || ec) {
    fail((dir_ / name).string() + ": cannot complete the step file" + (ec ? ": " + ec.message() : std::string()));
    std::filesystem::remove(part, ec);
    open_step_ = -1;
    return;
  }
  sync_dir(dir_);
  StepSummary s;
  s.step = open_step_;
  s.file = name;
  s.label = first_label_;
  s.rows = open_rows_;
  s.cycles = end.cycles;
  s.dropped = end.dropped;
  s.first_cycle = first_cycle_;
  s.last_cycle = last_cycle_;
  std::vector<StepSummary> all;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    steps_.push_back(s);
    all = steps_;
  }
  try {
    write_file_atomically(dir_ / kRecordingManifest, manifest_text(info_, all));
  } catch (const InputError& e) {
    fail(e.what());
  }
  steps_committed_.fetch_add(1);
  open_step_ = -1;
}

void RecordingWriter::discard_open() {
  if (file_ == nullptr) return;
  std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  std::filesystem::remove(dir_ / (step_file_name(open_step_) + ".part"), ec);
  open_step_ = -1;
}

}  // namespace sharc::io
