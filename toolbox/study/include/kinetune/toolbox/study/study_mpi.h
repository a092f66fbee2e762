#pragma once
// A study spread over the ranks of an MPI job (`mpirun -n P kinetune study STUDY --jobs T`):
// every rank runs designs on T worker threads (P x T in all), rank 0 among them. Rank 0's main
// thread coordinates: it hands out runs one at a time, to its own workers and to the other
// ranks as their workers free up (work sharing from one queue, so a slow run never holds up the
// rest), and is the only one to touch the results file. Only the main thread of a rank calls
// MPI (MPI_THREAD_FUNNELED); it waits by polling with short sleeps, so that it does not take a
// core from the workers. A run's record is the same as on the thread path (runs are
// deterministic and independent), and resuming works the same way. Built only with
// KINETUNE_WITH_MPI.

#include <string>

#include "kinetune/toolbox/study/study_runner.h"

namespace kinetune::toolbox {

/// MPI_Init / MPI_Finalize around a scope. Initialises only when the process was started by an
/// MPI launcher (so a plain `kinetune` call never pays for, or depends on, MPI).
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  bool active() const { return active_; }
  int rank() const { return rank_; }
  int size() const { return size_; }

  /// True when the environment shows an MPI launcher (mpirun, srun with PMI).
  static bool LaunchedByMpi();

 private:
  bool active_ = false;
  int rank_ = 0;
  int size_ = 1;
};

/// Runs the study over the session's ranks (needs size() >= 2), options.jobs worker threads on
/// each (0: all its cores). On rank 0 returns the counts, with runs_by_rank filled; on the
/// other ranks returns a default count. Rank 0 throws ConfigError for a results file of another
/// study (after telling the other ranks to stop).
StudyRunCount RunStudyMpi(const MpiSession& session, const StudyConfig& study,
                          const std::string& results_path, bool force,
                          const StudyRunOptions& options);

}  // namespace kinetune::toolbox
