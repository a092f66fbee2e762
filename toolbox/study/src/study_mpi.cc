#include "kinetune/toolbox/study/study_mpi.h"

#include <mpi.h>

#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <vector>

namespace kinetune::toolbox {

namespace {

constexpr int kTagWork = 1;    // rank 0 -> worker: run index, or -1 to stop
constexpr int kTagResult = 2;  // worker -> rank 0: the run's JSON record (or {"error": ...})

void SendIndex(int index, int worker) {
  MPI_Send(&index, 1, MPI_INT, worker, kTagWork, MPI_COMM_WORLD);
}

std::string ReceiveText(int* source) {
  MPI_Status status;
  MPI_Probe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &status);
  int length = 0;
  MPI_Get_count(&status, MPI_CHAR, &length);
  std::string text(static_cast<std::size_t>(length), '\0');
  MPI_Recv(text.data(), length, MPI_CHAR, status.MPI_SOURCE, kTagResult, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  *source = status.MPI_SOURCE;
  return text;
}

// Runs what rank 0 hands out, each by the grid engine as on the thread path (RunOne).
void Worker(const StudyConfig& study, const std::vector<StudyRun>& runs) {
  std::optional<StudyGrid> grid;
  std::string grid_error;
  try {
    grid.emplace(MakeStudyGrid(study, runs));
  } catch (const std::exception& e) {
    grid_error = e.what();  // sent back for the first run handed out
  }
  while (true) {
    int index = -1;
    MPI_Recv(&index, 1, MPI_INT, 0, kTagWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (index < 0) return;
    std::string text;
    try {
      if (!grid) throw std::runtime_error(grid_error);
      const auto i = static_cast<std::size_t>(index);
      const GridRun& run = grid->runs.at(i);
      text = StudyRecord(study, runs[i], RunOne(grid->grid, run), *grid->tracking[run.problem])
                 .dump();
    } catch (const std::exception& e) {
      text = nlohmann::json{{"error", e.what()}}.dump();
    }
    MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, 0, kTagResult, MPI_COMM_WORLD);
  }
}

}  // namespace

bool MpiSession::LaunchedByMpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

MpiSession::MpiSession(int* argc, char*** argv) {
  if (!LaunchedByMpi()) return;
  MPI_Init(argc, argv);
  active_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  if (active_) MPI_Finalize();
}

StudyRunCount RunStudyMpi(const MpiSession& session, const StudyConfig& study,
                          const std::string& results_path, bool force,
                          const StudyRunOptions& options) {
  const std::vector<StudyRun> runs = EnumerateRuns(study);
  const int workers = session.size() - 1;
  if (session.rank() != 0) {
    Worker(study, runs);
    return {};
  }
  auto stop_all = [&](int from) {
    for (int w = from; w <= workers; ++w) SendIndex(-1, w);
  };
  StudyRunCount count;
  count.total = static_cast<int>(runs.size());
  std::optional<StudyResultsFile> results;
  try {
    results.emplace(results_path, study.name, study.Fingerprint(), force);
  } catch (...) {
    stop_all(1);
    throw;
  }
  std::vector<int> pending;
  for (int i = 0; i < count.total; ++i) {
    if (results->finished().count(runs[i].key) == 0) pending.push_back(i);
  }
  count.skipped = count.total - static_cast<int>(pending.size());
  std::size_t next = 0;
  int busy = 0;
  for (int w = 1; w <= workers; ++w) {
    if (next < pending.size()) {
      SendIndex(pending[next++], w);
      ++busy;
    } else {
      SendIndex(-1, w);
    }
  }
  std::string first_error;
  while (busy > 0) {
    int source = 0;
    const nlohmann::json record = nlohmann::json::parse(ReceiveText(&source));
    --busy;
    if (record.contains("error")) {
      if (first_error.empty()) first_error = record["error"].get<std::string>();
    } else {
      results->Append(record);
      ++count.done;
      if (options.progress != nullptr) {
        *options.progress << "study " << study.name << ": " << count.skipped + count.done << "/"
                          << count.total << " runs (" << workers << " MPI workers)" << std::endl;
      }
    }
    const bool stopping = !first_error.empty() || (options.stop != nullptr && options.stop->load());
    if (!stopping && next < pending.size()) {
      SendIndex(pending[next++], source);
      ++busy;
    } else {
      SendIndex(-1, source);
    }
  }
  if (!first_error.empty()) throw std::runtime_error("study " + study.name + ": " + first_error);
  count.interrupted = options.stop != nullptr && options.stop->load();
  return count;
}

}  // namespace kinetune::toolbox
