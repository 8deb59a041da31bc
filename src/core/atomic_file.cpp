#include "unfurl/core/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "unfurl/core/strings.hpp"

namespace unfurl {
namespace {

std::string directory_of(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

Error errno_error(const std::string& what, const std::string& path) {
  return Error{cat("Failed to ", what, " ", path, ": ", std::strerror(errno))};
}

}  // namespace

Status write_file_atomic(const std::string& path, std::string_view bytes) {
  std::string temp = path + ".tmp.XXXXXX";
  const int fd = mkstemp(temp.data());
  if (fd < 0) return errno_error("create a temporary file for", path);
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      Error error = errno_error("write", temp);
      ::close(fd);
      ::unlink(temp.c_str());
      return error;
    }
    done += static_cast<size_t>(n);
  }
  // mkstemp creates 0600; the files we write are ordinary data files.
  if (::fchmod(fd, 0644) != 0 || ::fsync(fd) != 0) {
    Error error = errno_error("fsync", temp);
    ::close(fd);
    ::unlink(temp.c_str());
    return error;
  }
  ::close(fd);
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    Error error = errno_error("rename a temporary file onto", path);
    ::unlink(temp.c_str());
    return error;
  }
  const int dir = ::open(directory_of(path).c_str(), O_RDONLY | O_DIRECTORY);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return {};
}

Result<std::string> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return errno_error("open", path);
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) return errno_error("read", path);
  return contents.str();
}

}  // namespace unfurl
