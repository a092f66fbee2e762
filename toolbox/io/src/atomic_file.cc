#include "kinetune/toolbox/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "kinetune/toolbox/io/config_error.h"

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

void PrepareOutputFolder(const std::string& folder, const std::string& role) {
  const std::filesystem::path path(folder.empty() ? "." : folder);
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) {
    throw ConfigError(role + " '" + folder + "': cannot create it: " + ec.message());
  }
  if (!std::filesystem::is_directory(path, ec)) {
    throw ConfigError(role + " '" + folder + "' exists and is not a folder");
  }
  if (::access(path.c_str(), W_OK | X_OK) != 0) {
    throw ConfigError(role + " '" + folder + "' is not writable: " + std::strerror(errno));
  }
}

}  // namespace kinetune::toolbox
