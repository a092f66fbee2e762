#pragma once
// Output is never half-written: files are written to a temporary sibling, flushed to disk and
// renamed over the target, so a reader sees the old file or the whole new one.

#include <string>

namespace kinetune::toolbox {

/// Writes `content` to `path` atomically. Throws std::runtime_error naming the path and the
/// system's reason (unwritable folder, full disk); the target is then left untouched.
void WriteFileAtomically(const std::string& path, const std::string& content);

/// Creates `folder` (and its parents) if needed and checks that it is a writable folder, before
/// any work is done. Throws ConfigError "ROLE 'folder': ..." with the system's reason (a file in
/// the way, no permission), so that a bad --output is a bad-input error (exit 2), not a failure
/// after hours of work.
void PrepareOutputFolder(const std::string& folder, const std::string& role);

}  // namespace kinetune::toolbox
