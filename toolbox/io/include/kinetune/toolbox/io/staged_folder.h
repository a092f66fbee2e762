#pragma once
// An output folder that is never half-written: it is built in a hidden temporary sibling and
// renamed into place only when complete. An existing folder is never silently overwritten: it
// is replaced only with `force`, only when it looks like a folder of the same kind (it holds
// one of the kind's marker files) or is empty, and only once the new one is complete (the two
// are swapped in one rename where the system allows it). Design folders and exported
// controllers are written this way.

#include <string>
#include <vector>

namespace kinetune::toolbox {

/// What kind of folder is written, for --force and for messages.
struct FolderKind {
  std::string noun;                  ///< "design": "the finished design", "design folders"
  std::vector<std::string> markers;  ///< files of which every such folder holds one
};

/// Checks, before the work, that `folder` can be written: ConfigError when it exists and
/// `force` is false, when it exists but is not a folder of `kind` (no marker file) and not
/// empty, or when its parent cannot be created. Creates the parent folders.
void CheckReplaceableFolder(const std::string& folder, bool force, const FolderKind& kind);

/// The temporary folder of one output folder: write into path(), then Commit(). Destroyed
/// without a Commit (an exception on the way), it removes itself and the target is untouched.
class StagedFolder {
 public:
  /// CheckReplaceableFolder, then creates the temporary folder beside the target.
  /// ConfigError (see above) or std::runtime_error (cannot create it).
  StagedFolder(const std::string& folder, bool force, FolderKind kind);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  /// The temporary folder, to write into.
  const std::string& path() const { return temp_; }
  /// The target, absolute and normalised.
  const std::string& target() const { return target_; }

  /// Renames the temporary folder into place, replacing an existing target (force) in one
  /// swap where the file system allows it. ConfigError when the target appeared meanwhile
  /// without `force`; std::runtime_error when a rename fails.
  void Commit();

 private:
  std::string folder_;  // as given, for messages
  std::string target_;
  std::string temp_;
  FolderKind kind_;
  bool committed_ = false;
};

}  // namespace kinetune::toolbox
