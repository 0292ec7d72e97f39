#include "io/read_file.hpp"

#include <cerrno>
#include <filesystem>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace ccplan::detail {

std::string readRegularFile(const std::string& path, std::size_t maxBytes, const std::string& what) {
  namespace fs = std::filesystem;
  if (path.empty()) throw std::runtime_error(what + ": empty path");
  // The status first, for a message that names the common mistakes.
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw std::runtime_error(path + ": cannot open the " + what + " (no such file)");
  if (fs::is_directory(st)) throw std::runtime_error(path + ": is a directory, not a " + what);
  if (!fs::is_regular_file(st)) throw std::runtime_error(path + ": not a regular file (a device, FIFO or socket)");
  // The guarantee: opened without blocking (a FIFO swapped in after the check would block the
  // open), what was opened checked again, and at most maxBytes read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path + ": cannot open the " + what);
  struct ::stat opened {};
  if (::fstat(fd, &opened) != 0 || !S_ISREG(opened.st_mode)) {
    ::close(fd);
    throw std::runtime_error(path + ": not a regular file (a device, FIFO or socket)");
  }
  std::string text;
  char buffer[65536];
  for (;;) {
    const ::ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      ::close(fd);
      throw std::runtime_error(path + ": cannot read the " + what);
    }
    if (n == 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
    if (text.size() > maxBytes) {
      ::close(fd);
      throw std::runtime_error(path + ": more than the " + std::to_string(maxBytes) + " bytes allowed for a " + what);
    }
  }
  ::close(fd);
  return text;
}

}  // namespace ccplan::detail
