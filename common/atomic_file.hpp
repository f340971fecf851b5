// Files that are either complete or absent: content goes to "<path>.part" and is renamed onto
// <path> only when committed, so an interrupted run never leaves a truncated file that looks whole.
#pragma once
#include <fstream>
#include <stdexcept>
#include <string>

namespace granmix {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path, std::ios::openmode mode = std::ios::out | std::ios::trunc);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();  // not committed: the .part file is removed
  std::ofstream& stream() { return out_; }
  template <class T>
  AtomicFile& operator<<(const T& v) {
    out_ << v;
    return *this;
  }
  void commit();  // flush, check the stream, rename onto the final path; throws IoError
  // Flushes and closes, leaving "<path>.part" in place (a resumable, unfinished output).
  void release();
  const std::string& path() const { return path_; }

 private:
  std::string path_, part_;
  std::ofstream out_;
  bool committed_ = false;
};

struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Writes a whole file atomically.
void write_file_atomic(const std::string& path, const std::string& content);

// A whole file's bytes. Throws IoError when it cannot be opened.
std::string read_file_text(const std::string& path);

}  // namespace granmix
