// The command line's checked, atomic and locked outputs (output.hpp).
#include "output.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "cli.hpp"

namespace strata::cli {

namespace fs = std::filesystem;

namespace {
std::string err(const std::string& path, const char* what, int e) {
  return path + ": " + what + ": " + std::strerror(e);
}

// Writes all of `bytes` to fd, retrying short writes and EINTR.
bool write_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    bytes.remove_prefix(size_t(n));
  }
  return true;
}
}  // namespace

void refuse_output_over_input(const std::string& out, const std::vector<std::string>& inputs) {
  struct stat so;
  bool out_exists = ::stat(out.c_str(), &so) == 0;
  std::error_code ec;
  fs::path out_abs = fs::weakly_canonical(fs::absolute(out, ec), ec);
  for (const std::string& in : inputs) {
    if (in.empty()) continue;
    struct stat si;
    bool same = false;
    if (out_exists && ::stat(in.c_str(), &si) == 0) same = so.st_dev == si.st_dev && so.st_ino == si.st_ino;
    if (!same) {
      std::error_code ec2;
      fs::path in_abs = fs::weakly_canonical(fs::absolute(in, ec2), ec2);
      same = !ec && !ec2 && in_abs == out_abs;
    }
    if (same) throw UsageError("the output " + out + " is one of the inputs (" + in + "); refusing to overwrite it");
  }
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  static std::atomic<unsigned> counter{0};
  struct stat st;
  if (::stat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    // A device or a pipe (/dev/stdout, a FIFO): written in place, every write still checked.
    direct_ = true;
    tmp_ = path_;
    f_ = std::fopen(path_.c_str(), "wb");
    if (!f_) throw std::runtime_error(err(path_, "cannot write", errno));
    return;
  }
  // Through a symbolic link, the file it names is replaced (the link stays).
  std::error_code ec;
  fs::path real = fs::canonical(path_, ec);
  if (!ec) path_ = real.string();
  tmp_ = path_ + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  f_ = std::fopen(tmp_.c_str(), "wbx");
  if (!f_) throw std::runtime_error(err(tmp_, "cannot create", errno));
}

AtomicFile::~AtomicFile() {
  if (f_) std::fclose(f_);
  if (!committed_ && !direct_) ::unlink(tmp_.c_str());
}

void AtomicFile::write(std::string_view bytes) {
  if (!f_) throw std::runtime_error(path_ + ": write after commit");
  if (std::fwrite(bytes.data(), 1, bytes.size(), f_) != bytes.size()) throw std::runtime_error(err(tmp_, "cannot write", errno));
}

void AtomicFile::commit() {
  if (!f_) throw std::runtime_error(path_ + ": committed twice");
  errno = 0;
  bool ok = std::fflush(f_) == 0 && !std::ferror(f_) && (direct_ || ::fsync(fileno(f_)) == 0);
  int e = errno ? errno : EIO;
  bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!ok || !closed) throw std::runtime_error(err(path_, "cannot write", ok ? errno : e));
  if (direct_) {
    committed_ = true;
    return;
  }
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) throw std::runtime_error(err(path_, "cannot replace", errno));
  committed_ = true;
}

void write_file_atomic(const std::string& path, std::string_view text) {
  AtomicFile f(path);
  f.write(text);
  f.commit();
}

LockedOutput::LockedOutput(const std::string& path, bool append) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(err(path, "cannot write file", errno));
  struct stat st;
  regular_ = ::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode);
  if (!regular_) return;  // a pipe or a device (/dev/stdout): nothing to lock or truncate
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    int e = errno;
    ::close(fd_);
    fd_ = -1;
    if (e == EWOULDBLOCK) throw std::runtime_error(path + ": another strata run is writing it (the file is locked)");
    throw std::runtime_error(err(path, "cannot lock", e));
  }
  if (!append && ::ftruncate(fd_, 0) != 0) throw std::runtime_error(err(path, "cannot truncate", errno));
  if (::lseek(fd_, 0, SEEK_END) < 0) throw std::runtime_error(err(path, "cannot seek", errno));
}

LockedOutput::~LockedOutput() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

void LockedOutput::truncate(size_t size) {
  if (regular_ && (::ftruncate(fd_, off_t(size)) != 0 || ::lseek(fd_, 0, SEEK_END) < 0))
    throw std::runtime_error(err(path_, "cannot truncate", errno));
}

void LockedOutput::write(std::string_view bytes) {
  if (fd_ < 0) throw std::runtime_error(path_ + ": write after close");
  if (!write_all(fd_, bytes)) throw std::runtime_error(err(path_, "cannot write", errno));
}

void LockedOutput::close() {
  if (fd_ < 0) return;
  bool ok = !regular_ || ::fsync(fd_) == 0;
  int e = errno;
  bool closed = ::close(fd_) == 0;
  fd_ = -1;
  if (!ok || !closed) throw std::runtime_error(err(path_, "cannot write", ok ? errno : e));
}

bool check_stdout() {
  errno = 0;
  std::cout.flush();
  bool ok = !std::cout.bad();
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) ok = false;
  if (!ok && errno == 0) errno = EIO;
  return ok;
}

}  // namespace strata::cli
