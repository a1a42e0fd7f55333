// Reading whole input files with a size cap (strata/logic/io.hpp).
#include "strata/logic/io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "strata/logic/engine.hpp"

namespace strata::logic {

namespace {
std::string mb(size_t bytes) {
  size_t m = bytes >> 20;
  return m ? std::to_string(m) + " MB" : std::to_string(bytes) + " bytes";
}
}  // namespace

std::string read_file(const std::string& path, size_t max_bytes) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(path + ": cannot open: " + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st;
  if (fstat(fd, &st) != 0) throw IoError(path + ": cannot open: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw IoError(path + ": cannot open: is a directory");
  auto too_large = [&] { return IoError(path + ": file is larger than the limit of " + mb(max_bytes)); };
  std::string out;
  if (S_ISREG(st.st_mode)) {
    if (size_t(st.st_size) > max_bytes) throw too_large();
    out.reserve(size_t(st.st_size));
  }
  char buf[1 << 16];
  for (;;) {
    ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw IoError(path + ": read error: " + std::strerror(errno));
    }
    if (n == 0) break;
    if (out.size() + size_t(n) > max_bytes) throw too_large();
    out.append(buf, size_t(n));
  }
  return out;
}

}  // namespace strata::logic
