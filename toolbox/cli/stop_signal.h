#pragma once
// SIGINT and SIGTERM ask a long command (design, study) to stop cleanly: the flag is watched
// by the solvers' observers, finished work is written, the exit status is 130. SA_RESETHAND:
// a second signal ends the program at once, so a stuck process can still be stopped.

#include <atomic>

namespace kinetune::cli {

/// Installs the handlers (idempotent) and returns the flag they set.
const std::atomic<bool>& InstallStopHandlers();

}  // namespace kinetune::cli
