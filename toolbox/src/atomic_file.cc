#include "kinetune/toolbox/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace kinetune::toolbox {

void WriteFileAtomically(const std::string& path, const std::string& content) {
  const std::filesystem::path target(path);
  // Appended piecewise: GCC 12 at -O3 warns falsely (-Wrestrict) on "." + name + "...".
  std::string hidden_name = ".";
  hidden_name += target.filename().string();
  hidden_name += ".tmp.XXXXXX";
  const std::string pattern = (target.parent_path() / hidden_name).string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  auto fail = [&](const std::string& what) {
    throw std::runtime_error("cannot write '" + path + "': " + what + ": " +
                             std::strerror(errno));
  };
  const int fd = ::mkstemp(name.data());
  if (fd < 0) fail("creating a temporary file");
  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int saved = errno;
      ::close(fd);
      ::unlink(name.data());
      errno = saved;
      fail("writing");
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::fchmod(fd, 0644) != 0) {
    const int saved = errno;
    ::close(fd);
    ::unlink(name.data());
    errno = saved;
    fail("flushing");
  }
  ::close(fd);
  if (std::rename(name.data(), path.c_str()) != 0) {
    const int saved = errno;
    ::unlink(name.data());
    errno = saved;
    fail("renaming the temporary file");
  }
}

}  // namespace kinetune::toolbox
