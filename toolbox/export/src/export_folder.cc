#include "kinetune/toolbox/export/export_folder.h"

#include <filesystem>

#include "kinetune/toolbox/io/atomic_file.h"
#include "kinetune/toolbox/io/staged_folder.h"

namespace kinetune::toolbox {

namespace {

const FolderKind kExportFolder{"export", {"kt_controller.h", "kt_controller.hpp"}};

}  // namespace

void CheckExportFolder(const std::string& folder, bool force) {
  CheckReplaceableFolder(folder, force, kExportFolder);
}

std::string WriteExportFolder(const std::vector<ExportedFile>& files, const std::string& folder,
                              bool force) {
  StagedFolder staged(folder, force, kExportFolder);
  for (const ExportedFile& file : files) {
    WriteFileAtomically((std::filesystem::path(staged.path()) / file.name).string(), file.text);
  }
  staged.Commit();
  return staged.target();
}

}  // namespace kinetune::toolbox
