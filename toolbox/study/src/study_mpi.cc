#include "kinetune/toolbox/study/study_mpi.h"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

namespace kinetune::toolbox {

namespace {

constexpr int kTagReady = 1;   // rank r -> 0: its worker threads (once, at the start)
constexpr int kTagWork = 2;    // 0 -> rank r: a run index, or -1: no more work
constexpr int kTagResult = 3;  // rank r -> 0: a run's JSON record (or {"error": ...})

// The main thread of a rank polls MPI and its workers' queues; between polls it sleeps, so
// that it leaves the cores to the workers (a blocking MPI receive would busy-wait on one).
constexpr auto kPoll = std::chrono::milliseconds(2);

int WorkerThreads(const StudyRunOptions& options) {
  if (options.jobs > 0) return options.jobs;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

// What a rank's worker threads share with its main thread: run indices in, records out.
class LocalQueue {
 public:
  void Push(int index) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      work_.push_back(index);
    }
    ready_.notify_one();
  }
  void Close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    ready_.notify_all();
  }
  /// The next run index; nullopt once closed and empty.
  std::optional<int> Pop() {
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait(lock, [&] { return closed_ || !work_.empty(); });
    if (work_.empty()) return std::nullopt;
    const int index = work_.front();
    work_.pop_front();
    return index;
  }
  void Finish(std::string text) {
    std::lock_guard<std::mutex> lock(mutex_);
    done_.push_back(std::move(text));
  }
  std::vector<std::string> TakeDone() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> out(done_.begin(), done_.end());
    done_.clear();
    return out;
  }

 private:
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<int> work_;
  std::deque<std::string> done_;
  bool closed_ = false;
};

// Runs what the queue holds, each by the grid engine as on the thread path (RunOne), until the
// queue closes. The record (or the error) goes back through the queue.
void WorkerLoop(const StudyConfig& study, const std::vector<StudyRun>& runs,
                const std::optional<StudyGrid>& grid, const std::string& grid_error,
                LocalQueue& queue) {
  while (const std::optional<int> index = queue.Pop()) {
    std::string text;
    try {
      if (!grid) throw std::runtime_error(grid_error);
      const auto i = static_cast<std::size_t>(*index);
      const GridRun& run = grid->runs.at(i);
      text = StudyRecord(study, runs[i], RunOne(grid->grid, run), *grid->tracking[run.problem],
                         grid->open_loop_bounds[run.problem])
                 .dump();
    } catch (const std::exception& e) {
      text = nlohmann::json{{"error", e.what()}}.dump();
    }
    queue.Finish(std::move(text));
  }
}

class WorkerPool {
 public:
  WorkerPool(const StudyConfig& study, const std::vector<StudyRun>& runs, int threads) {
    try {
      grid_.emplace(MakeStudyGrid(study, runs));
    } catch (const std::exception& e) {
      grid_error_ = e.what();  // sent back for every run handed out
    }
    for (int t = 0; t < threads; ++t) {
      threads_.emplace_back([&, this] { WorkerLoop(study, runs, grid_, grid_error_, queue_); });
    }
  }
  ~WorkerPool() { Join(); }
  LocalQueue& queue() { return queue_; }
  void Join() {
    queue_.Close();
    for (std::thread& t : threads_) {
      if (t.joinable()) t.join();
    }
  }

 private:
  std::optional<StudyGrid> grid_;
  std::string grid_error_;
  LocalQueue queue_;
  std::vector<std::thread> threads_;
};

void SendInt(int value, int rank, int tag) {
  MPI_Send(&value, 1, MPI_INT, rank, tag, MPI_COMM_WORLD);
}

// A message of `tag` from any rank, if one is waiting.
bool Poll(int tag, MPI_Status* status) {
  int flag = 0;
  MPI_Iprobe(MPI_ANY_SOURCE, tag, MPI_COMM_WORLD, &flag, status);
  return flag != 0;
}

// The worker threads of every other rank, as each announces them (index = rank; 0 for rank 0).
std::vector<int> CollectReady(int ranks) {
  std::vector<int> threads(ranks, 0);
  MPI_Status status;
  for (int announced = 0; announced < ranks - 1;) {
    if (!Poll(kTagReady, &status)) {
      std::this_thread::sleep_for(kPoll);
      continue;
    }
    MPI_Recv(&threads[status.MPI_SOURCE], 1, MPI_INT, status.MPI_SOURCE, kTagReady, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    ++announced;
  }
  return threads;
}

std::string ReceiveText(const MPI_Status& status) {
  int length = 0;
  MPI_Get_count(&status, MPI_CHAR, &length);
  std::string text(static_cast<std::size_t>(length), '\0');
  MPI_Recv(text.data(), length, MPI_CHAR, status.MPI_SOURCE, kTagResult, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return text;
}

// Ranks 1..P-1: announce the workers, run what rank 0 sends, send back the records.
void RunRemoteRank(const StudyConfig& study, const std::vector<StudyRun>& runs,
                   const StudyRunOptions& options) {
  const int threads = WorkerThreads(options);
  WorkerPool pool(study, runs, threads);
  SendInt(threads, 0, kTagReady);
  int in_flight = 0;
  bool no_more = false;
  while (!no_more || in_flight > 0) {
    bool idle = true;
    for (std::string& text : pool.queue().TakeDone()) {
      MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, 0, kTagResult, MPI_COMM_WORLD);
      --in_flight;
      idle = false;
    }
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(0, kTagWork, MPI_COMM_WORLD, &flag, &status);
    if (flag != 0) {
      int index = -1;
      MPI_Recv(&index, 1, MPI_INT, 0, kTagWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (index < 0) {
        no_more = true;
      } else {
        pool.queue().Push(index);
        ++in_flight;
      }
      idle = false;
    }
    if (idle) std::this_thread::sleep_for(kPoll);
  }
  pool.Join();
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
  // Worker threads never call MPI; the main thread of each rank does it all.
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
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
  const int ranks = session.size();
  if (session.rank() != 0) {
    RunRemoteRank(study, runs, options);
    return {};
  }
  // Runs in flight per rank (0: its own workers), and the ranks told "no more work" (a rank is
  // released once it gets no more work and has none in flight).
  std::vector<int> in_flight(ranks, 0);
  std::vector<bool> released(ranks, false);
  released[0] = true;
  auto release = [&](int rank) {
    if (released[rank]) return;
    SendInt(-1, rank, kTagWork);
    released[rank] = true;
  };

  StudyRunCount count;
  count.total = static_cast<int>(runs.size());
  count.runs_by_rank.assign(ranks, 0);
  std::optional<StudyResultsFile> results;
  try {
    results.emplace(results_path, study.name, study.Fingerprint(), force);
  } catch (...) {
    // Every other rank announces itself first; then it can be told to stop.
    CollectReady(ranks);
    for (int r = 1; r < ranks; ++r) release(r);
    throw;
  }
  std::vector<int> pending;
  for (int i = 0; i < count.total; ++i) {
    if (results->finished().count(runs[i].key) == 0) pending.push_back(i);
  }
  count.skipped = count.total - static_cast<int>(pending.size());
  std::size_t next = 0;
  std::string first_error;
  auto stopping = [&] {
    return !first_error.empty() || (options.stop != nullptr && options.stop->load());
  };
  // Hands the next run to `rank` (0: a local worker); false when there is none to hand.
  WorkerPool local(study, runs, WorkerThreads(options));
  auto hand_out = [&](int rank) {
    if (stopping() || next >= pending.size()) return false;
    const int index = pending[next++];
    if (rank == 0) {
      local.queue().Push(index);
    } else {
      SendInt(index, rank, kTagWork);
    }
    ++in_flight[rank];
    return true;
  };
  auto take = [&](int rank, const std::string& text) {
    --in_flight[rank];
    const nlohmann::json record = nlohmann::json::parse(text);
    if (record.contains("error")) {
      if (first_error.empty()) first_error = record["error"].get<std::string>();
      return;
    }
    try {
      results->Append(record);
    } catch (const std::exception& e) {
      // The other ranks' runs in flight are still received, then the error is thrown.
      if (first_error.empty()) first_error = e.what();
      return;
    }
    ++count.done;
    ++count.runs_by_rank[rank];
    if (options.progress != nullptr) {
      *options.progress << "study " << study.name << ": " << count.skipped + count.done << "/"
                        << count.total << " runs (" << ranks << " MPI ranks)" << std::endl;
    }
  };
  // Every rank gets work from the start: the first runs are handed out once all have
  // announced their workers (rank 0's own first).
  std::vector<int> threads = CollectReady(ranks);
  threads[0] = WorkerThreads(options);
  for (int r = 0; r < ranks; ++r) {
    for (int t = 0; t < threads[r]; ++t) hand_out(r);
    if (r > 0 && in_flight[r] == 0) release(r);
  }
  auto busy = [&] {
    for (int r = 0; r < ranks; ++r) {
      if (in_flight[r] > 0 || !released[r]) return true;
    }
    return false;
  };
  while (busy()) {
    bool idle = true;
    for (const std::string& text : local.queue().TakeDone()) {
      take(0, text);
      hand_out(0);
      idle = false;
    }
    MPI_Status status;
    if (Poll(kTagResult, &status)) {
      const int source = status.MPI_SOURCE;
      take(source, ReceiveText(status));
      if (!hand_out(source) && in_flight[source] == 0) release(source);
      idle = false;
    }
    if (idle) std::this_thread::sleep_for(kPoll);
  }
  local.Join();
  for (const std::string& text : local.queue().TakeDone()) take(0, text);
  if (!first_error.empty()) throw std::runtime_error("study " + study.name + ": " + first_error);
  count.interrupted = options.stop != nullptr && options.stop->load();
  return count;
}

}  // namespace kinetune::toolbox
