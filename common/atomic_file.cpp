#include "common/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace granmix {

AtomicFile::AtomicFile(std::string path, std::ios::openmode mode)
    : path_(std::move(path)), part_(path_ + ".part") {
  out_.open(part_, mode);
  if (!out_) throw IoError("cannot write " + part_ + ": " + std::strerror(errno));
  out_.precision(17);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::remove(part_.c_str());
  }
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_) throw IoError("write failed for " + part_);
  out_.close();
  if (std::rename(part_.c_str(), path_.c_str()) != 0)
    throw IoError("cannot rename " + part_ + " to " + path_ + ": " + std::strerror(errno));
  committed_ = true;
}

void AtomicFile::release() {
  out_.flush();
  if (!out_) throw IoError("write failed for " + part_);
  out_.close();
  committed_ = true;  // nothing left for the destructor to remove
}

void write_file_atomic(const std::string& path, const std::string& content) {
  AtomicFile f(path);
  f.stream() << content;
  f.commit();
}

std::string read_file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot read " + path + ": " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace granmix
