#include "cli/sweep.hpp"

#include "cli/pattern.hpp"
#include "output/files.hpp"
#include "output/result_writer.hpp"
#include "study/study.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include <unistd.h>

#ifdef SKYMBD_HAVE_MPI
#define OMPI_SKIP_MPICXX 1  // the C interface only
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace skymbd::cli {

namespace {

void sayError(const std::string& message) { std::fprintf(stderr, "skymbd: %s\n", oneLine(message).c_str()); }

// the size of the MPI job mpirun (Open MPI, or a PMI launcher) started this process in; 0 when
// it was not started so
long launcherSize() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* s = std::getenv(v)) return std::atol(s);
  return std::getenv("PMIX_RANK") ? 1 : 0;
}

// MPI for the time of a sweep: initialised only under mpirun (a CLI started alone never touches
// MPI), finalised on the way out
class MpiSession {
 public:
  MpiSession() {
#ifdef SKYMBD_HAVE_MPI
    if (launcherSize() > 0) {
      // Open MPI's point-to-point layer and transports where the environment (the user, or
      // mpirun's --mca) chose none: the sweep sends one message a rank, so what matters is the
      // start-up, and probing for UCX and InfiniBand took 0.26 s of MPI_Init here against 0.05 s
      // for these (docs/performance.md, "Design studies"); TCP keeps it working across machines.
      // (An environment variable outranks Open MPI's mca-params.conf: SKYMBD_MPI_DEFAULTS=0
      // leaves the choice to a site's configuration file.)
      const char* defaults = std::getenv("SKYMBD_MPI_DEFAULTS");
      if (!defaults || std::strcmp(defaults, "0") != 0) {
        setenv("OMPI_MCA_pml", "ob1", 0);
        setenv("OMPI_MCA_btl", "self,vader,tcp", 0);
      }
      int provided = 0;
      MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);  // only the main thread calls MPI
      active_ = true;
      MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
      MPI_Comm_size(MPI_COMM_WORLD, &size_);
    }
#endif
  }
  ~MpiSession() {
#ifdef SKYMBD_HAVE_MPI
    if (active_) MPI_Finalize();
#endif
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool active() const { return active_; }
  /// Every rank leaves with rank 0's code.
  int agree(int code) const {
#ifdef SKYMBD_HAVE_MPI
    if (active_) MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
#endif
    return code;
  }

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

// the runs `which` of the study, `jobs` at a time on threads of this process (each run its own
// model, system, solver and simulation: nothing mutable shared), each result in its place
void runAll(const study::Study& st, const std::vector<std::size_t>& which, int jobs, std::vector<study::RunResult>& results) {
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= which.size()) return;
      results[which[k]] = study::runStudy(st, which[k]);
    }
  };
  const std::size_t threads = std::min<std::size_t>(static_cast<std::size_t>(std::max(jobs, 1)), std::max<std::size_t>(which.size(), 1));
  std::vector<std::thread> pool;
  for (std::size_t j = 1; j < threads; ++j) {
    try {
      pool.emplace_back(work);
    } catch (const std::system_error&) {
      break;  // fewer threads than asked: the ones there take the runs
    }
  }
  work();
  for (std::thread& t : pool) t.join();
}

#ifdef SKYMBD_HAVE_MPI
// the results of the other ranks into results on rank 0: one message per rank, (index, length,
// bytes) per run
void gather(const MpiSession& mpi, const std::vector<std::size_t>& mine, std::vector<study::RunResult>& results) {
  if (mpi.rank() != 0) {
    std::string msg;
    for (std::size_t i : mine) {
      const std::string b = study::serialize(results[i]);
      const std::uint64_t idx = i, len = b.size();
      msg.append(reinterpret_cast<const char*>(&idx), sizeof idx);
      msg.append(reinterpret_cast<const char*>(&len), sizeof len);
      msg += b;
    }
    if (msg.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw std::runtime_error("the results of one rank exceed 2 GB: use more ranks");
    MPI_Send(msg.data(), static_cast<int>(msg.size()), MPI_BYTE, 0, 1, MPI_COMM_WORLD);
    return;
  }
  for (int k = 1; k < mpi.size(); ++k) {
    MPI_Status status;
    MPI_Probe(MPI_ANY_SOURCE, 1, MPI_COMM_WORLD, &status);
    int count = 0;
    MPI_Get_count(&status, MPI_BYTE, &count);
    std::string msg(static_cast<std::size_t>(count), '\0');
    MPI_Recv(msg.data(), count, MPI_BYTE, status.MPI_SOURCE, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    std::size_t at = 0;
    while (at + 16 <= msg.size()) {
      std::uint64_t idx = 0, len = 0;
      std::memcpy(&idx, msg.data() + at, 8);
      std::memcpy(&len, msg.data() + at + 8, 8);
      at += 16;
      if (idx >= results.size() || at + len > msg.size()) throw std::runtime_error("a result from another rank is damaged");
      results[idx] = study::deserialize(msg.substr(at, len));
      at += len;
    }
  }
}
#endif

// the table's place: not the study or the model, a directory that takes files
void checkOutput(const study::Study& st, const std::string& out) {
  refuseOverwritingModel(st.file, out);
  refuseOverwritingModel(st.model_file, out);
  std::error_code ec;
  if (std::filesystem::is_directory(out, ec)) throw std::invalid_argument(out + ": the table cannot be written there: it is a directory");
  const std::filesystem::path dir = std::filesystem::path(out).parent_path();
  if (!std::filesystem::exists(out, ec) && ::access(dir.empty() ? "." : dir.c_str(), W_OK) != 0)
    throw std::invalid_argument(out + ": the table cannot be written there: " + std::strerror(errno));
}

}  // namespace

int cmdSweep(const SweepArgs& a) {
  const MpiSession mpi;
  const bool root = mpi.rank() == 0;
#ifndef SKYMBD_HAVE_MPI
  if (launcherSize() > 1) {
    sayError("sweep: started by mpirun with " + std::to_string(launcherSize()) +
             " processes, but this skymbd was built without MPI (install libopenmpi-dev and build again)");
    return kExitBadInput;
  }
#endif
  const auto t0 = std::chrono::steady_clock::now();
  // every rank reads the study (the same file): the same runs, the same errors, said once
  study::Study st;
  std::string error;
  try {
    st = study::readStudyFile(a.study);
    checkOutput(st, a.out);
  } catch (const ModelError& e) {
    error = e.what();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    error = what.rfind(a.study, 0) == 0 ? what : a.study + ": " + what;
  } catch (const std::exception& e) {
    error = a.study + ": " + e.what();
  }
  if (!error.empty()) {
    if (root) sayError(error);
    return mpi.agree(kExitBadInput);
  }
  const std::size_t n = st.runs.size();
  std::vector<std::size_t> mine;
  for (std::size_t i = static_cast<std::size_t>(mpi.rank()); i < n; i += static_cast<std::size_t>(mpi.size())) mine.push_back(i);
  std::vector<study::RunResult> results(n);
  runAll(st, mine, a.jobs, results);
  int code = 0;
  try {
#ifdef SKYMBD_HAVE_MPI
    if (mpi.active() && mpi.size() > 1) gather(mpi, mine, results);
#endif
    if (root) {
      // HDF5 by the extension, as `skymbd run -o` chooses
      const bool hdf5 = output::isHdf5Path(a.out);
      if (hdf5) study::writeTableHdf5(st, results, a.out, a.timing);
      else output::writeFileWhole(a.out, study::tableCsv(st, results, a.timing), "the table");
      std::size_t failed = 0;
      double busy = 0.0;
      for (const study::RunResult& r : results) {
        failed += r.ok ? 0 : 1;
        busy += r.wall_seconds;
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!a.quiet)
        std::printf("sweep %s: %zu runs of %s (%zu ok, %zu failed), %d process%s x %d job%s; wall %.3f s, runs %.3f s -> %s\n",
                    a.study.c_str(), n, st.model_file.c_str(), n - failed, failed, mpi.size(), mpi.size() == 1 ? "" : "es",
                    a.jobs, a.jobs == 1 ? "" : "s", wall, busy, a.out.c_str());
      if (failed > 0) {
        const char* where = hdf5 ? "ok 0, the reason in the dataset error of " : "status failed, the reason in the column error of ";
        sayError(a.study + ": " + std::to_string(failed) + " of " + std::to_string(n) + " runs failed (" + where + a.out + ")");
        code = kExitFailed;
      }
    }
  } catch (const std::exception& e) {
    sayError(a.study + ": " + e.what());
    code = kExitBadInput;
  }
  std::fflush(stdout);
  return mpi.agree(code);
}

}  // namespace skymbd::cli
