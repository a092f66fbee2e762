#include "kinetune/toolbox/io/staged_folder.h"

#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

namespace fs = std::filesystem;

namespace {

std::string ErrnoText() { return std::strerror(errno); }

// "out/x/" and "out/x" name the same folder; its parent must be known to build beside it.
fs::path NormalTarget(const std::string& folder) {
  if (folder.empty()) throw ConfigError("output folder: empty path");
  fs::path target = fs::absolute(fs::path(folder)).lexically_normal();
  if (target.filename().empty()) target = target.parent_path();
  if (target == target.root_path()) {
    throw ConfigError("output folder '" + folder + "': must not be the root folder");
  }
  return target;
}

bool HoldsMarker(const fs::path& folder, const FolderKind& kind) {
  for (const std::string& marker : kind.markers) {
    if (fs::exists(folder / marker)) return true;
  }
  return false;
}

std::string MarkerList(const FolderKind& kind) {
  std::string list;
  for (std::size_t i = 0; i < kind.markers.size(); ++i) {
    list += (i == 0 ? "" : " or ") + kind.markers[i];
  }
  return list;
}

}  // namespace

void CheckReplaceableFolder(const std::string& folder, bool force, const FolderKind& kind) {
  const fs::path target = NormalTarget(folder);
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(target, ec);
  if (fs::exists(status)) {
    if (!fs::is_directory(status)) {
      throw ConfigError("output folder '" + folder + "' exists and is not a folder");
    }
    if (!force) {
      throw ConfigError("output folder '" + folder +
                        "' exists; choose another one or pass --force to replace it");
    }
    if (!HoldsMarker(target, kind) && !fs::is_empty(target, ec)) {
      throw ConfigError("output folder '" + folder + "' exists and is not a kinetune " + kind.noun +
                        " folder (no " + MarkerList(kind) + "); --force replaces only " +
                        kind.noun + " folders");
    }
  }
  fs::create_directories(target.parent_path(), ec);
  if (ec || !fs::is_directory(target.parent_path())) {
    throw ConfigError("output folder '" + folder + "': cannot create its parent '" +
                      target.parent_path().string() + "'" +
                      (ec ? ": " + ec.message() : std::string()));
  }
  if (::access(target.parent_path().c_str(), W_OK) != 0) {
    throw ConfigError("output folder '" + folder + "': its parent '" +
                      target.parent_path().string() + "' is not writable: " + ErrnoText());
  }
}

StagedFolder::StagedFolder(const std::string& folder, bool force, FolderKind kind)
    : folder_(folder), kind_(std::move(kind)) {
  CheckReplaceableFolder(folder, force, kind_);
  const fs::path target = NormalTarget(folder);
  target_ = target.string();
  // Appended piecewise: GCC 12 at -O3 warns falsely (-Wrestrict) on "." + name + "...".
  std::string hidden_name = ".";
  hidden_name += target.filename().string();
  hidden_name += ".tmp-XXXXXX";
  std::string pattern = (target.parent_path() / hidden_name).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error("cannot create a temporary folder beside '" + folder +
                             "': " + ErrnoText());
  }
  temp_ = pattern;
  // mkdtemp makes the folder private (0700); an output folder is an ordinary one.
  std::error_code perm_error;
  fs::permissions(temp_,
                  fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                      fs::perms::others_read | fs::perms::others_exec,
                  perm_error);
}

StagedFolder::~StagedFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(temp_, ec);
}

void StagedFolder::Commit() {
  const fs::path temp(temp_);
  const fs::path target(target_);
  const std::string& folder = folder_;
  // One rename. An existing folder is swapped with the new one atomically (RENAME_EXCHANGE),
  // then the old one, now in the temporary name, is removed.
  if (!fs::exists(fs::symlink_status(target))) {
    if (::renameat2(AT_FDCWD, temp.c_str(), AT_FDCWD, target.c_str(), RENAME_NOREPLACE) != 0) {
      if (errno == EEXIST) {
        throw ConfigError("output folder '" + folder + "' appeared while the " + kind_.noun +
                          " ran; nothing was replaced");
      }
      if (errno != EINVAL && errno != ENOSYS) {
        throw std::runtime_error("cannot rename the finished " + kind_.noun + " to '" + folder +
                                 "': " + ErrnoText());
      }
      // File systems without renameat2 flags: a plain rename (refuses non-empty folders).
      if (std::rename(temp.c_str(), target.c_str()) != 0) {
        throw std::runtime_error("cannot rename the finished " + kind_.noun + " to '" + folder +
                                 "': " + ErrnoText());
      }
    }
  } else {
    if (::renameat2(AT_FDCWD, temp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) != 0) {
      if (errno != EINVAL && errno != ENOSYS) {
        throw std::runtime_error("cannot replace '" + folder + "': " + ErrnoText());
      }
      const fs::path old = temp.string() + ".old";
      fs::rename(target, old);
      fs::rename(temp, target);
      committed_ = true;
      fs::remove_all(old);
    } else {
      fs::remove_all(temp);  // now holds the replaced folder
    }
  }
  committed_ = true;
}

}  // namespace kinetune::toolbox
