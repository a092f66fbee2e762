#pragma once
// The output folder of `kinetune export`, written like a design folder (io/staged_folder.h):
// assembled beside its target and renamed into place whole; an existing folder is replaced
// only with --force and only when it is an export folder (it holds kt_controller.h or
// kt_controller.hpp) or empty.

#include <string>
#include <vector>

#include "kinetune/toolbox/export/controller_files.h"

namespace kinetune::toolbox {

/// Checks, before the work, that `folder` can be written (CheckReplaceableFolder).
void CheckExportFolder(const std::string& folder, bool force);

/// Writes `files` as the folder. Returns its absolute path. ConfigError (see
/// CheckExportFolder) or std::runtime_error (disk); the target is untouched on failure.
std::string WriteExportFolder(const std::vector<ExportedFile>& files, const std::string& folder,
                              bool force);

}  // namespace kinetune::toolbox
