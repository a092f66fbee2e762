#pragma once
// Output is never half-written: files are written to a temporary sibling, flushed to disk and
// renamed over the target, so a reader sees the old file or the whole new one.

#include <string>

namespace kinetune::toolbox {

/// Writes `content` to `path` atomically. Throws std::runtime_error naming the path and the
/// system's reason (unwritable folder, full disk); the target is then left untouched.
void WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace kinetune::toolbox
