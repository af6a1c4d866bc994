#include "agglofit/calibration/farm.h"

#ifdef AGGLOFIT_WITH_MPI
#include <mpi.h>
#endif
#include <fcntl.h>
#include <unistd.h>

#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <stdexcept>

namespace agglofit::calibration::farm {

namespace {

int rank = 0, size = 1;  // in the job (MPI_COMM_WORLD)
int local_scopes = 0;     // Local scopes alive: the farm is this rank alone
bool started = false;
int error_fd = 2;  // the standard error as it was before the session silenced it
std::string scratch;

// A launcher's environment: Open MPI's mpirun, or a PMI/PMIx launcher (srun, hydra).
bool LaunchedByMpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

// Byte strings end to end, each after its length (8 bytes, this machine's order: the ranks of one
// job run the same binary).
std::string Pack(const std::vector<std::string>& items) {
  std::string out;
  auto put = [&](std::uint64_t n) { out.append(reinterpret_cast<const char*>(&n), sizeof n); };
  put(items.size());
  for (const std::string& s : items) {
    put(s.size());
    out += s;
  }
  return out;
}

std::vector<std::string> Unpack(const char* p, std::size_t size_bytes) {
  std::size_t at = 0;
  auto get = [&] {
    std::uint64_t n = 0;
    if (at + sizeof n > size_bytes) throw std::runtime_error("farm: a gathered message is cut short");
    std::memcpy(&n, p + at, sizeof n);
    at += sizeof n;
    return n;
  };
  std::vector<std::string> items(get());
  for (std::string& s : items) {
    const std::uint64_t n = get();
    if (at + n > size_bytes) throw std::runtime_error("farm: a gathered message is cut short");
    s.assign(p + at, n);
    at += n;
  }
  return items;
}

// "2-3" or "1, 3": the ranks that own no run.
std::string IdleRanks(const std::set<int>& busy) {
  std::string out;
  for (int r = 0; r < Size();) {
    if (busy.count(r)) {
      ++r;
      continue;
    }
    int last = r;
    while (last + 1 < Size() && !busy.count(last + 1)) ++last;
    if (!out.empty()) out += ", ";
    out += std::to_string(r);
    if (last > r) {
      out += '-';
      out += std::to_string(last);
    }
    r = last + 1;
  }
  return out;
}

}  // namespace

int Rank() { return local_scopes ? 0 : rank; }
int Size() { return local_scopes ? 1 : size; }
bool IsRoot() { return Rank() == 0; }
int WorldRank() { return rank; }
int WorldSize() { return size; }
int WorldRankOf(int r) { return local_scopes ? rank : r; }
bool Built() {
#ifdef AGGLOFIT_WITH_MPI
  return true;
#else
  return false;
#endif
}

Local::Local() { ++local_scopes; }
Local::~Local() { --local_scopes; }

Session::Session(int& argc, char**& argv) {
#ifdef AGGLOFIT_WITH_MPI
  if (!LaunchedByMpi()) return;
  int provided = 0;
  // Only the main thread calls MPI; the engine's OpenMP threads never do.
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  started = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (rank != 0) {
    error_fd = dup(2);
    const int null = open("/dev/null", O_WRONLY);
    std::fflush(stdout);
    std::fflush(stderr);
    dup2(null, 1);
    dup2(null, 2);
    close(null);
  }
#else
  (void)argc;
  (void)argv;
#endif
}

Session::~Session() {
  if (!scratch.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(scratch, ec);
  }
#ifdef AGGLOFIT_WITH_MPI
  if (started) MPI_Finalize();
#endif
}

void Fail(const std::string& message) {
  const std::string line = (rank == 0 ? "agglofit: error: " : "agglofit: rank " + std::to_string(rank) + ": error: ") + message + "\n";
  if (write(error_fd, line.data(), line.size()) < 0) {
    // Nowhere left to report it.
  }
#ifdef AGGLOFIT_WITH_MPI
  if (started && size > 1) MPI_Abort(MPI_COMM_WORLD, 1);
#endif
}

std::string ScratchDir() {
  if (scratch.empty()) {
    scratch = (std::filesystem::temp_directory_path() /
               ("agglofit_rank" + std::to_string(rank) + "_" + std::to_string(getpid())))
                  .string();
    std::filesystem::create_directories(scratch);
  }
  return scratch;
}

std::vector<std::vector<std::string>> AllGather(const std::vector<std::string>& mine) {
  const std::string packed = Pack(mine);
  if (Size() == 1) return {Unpack(packed.data(), packed.size())};
#ifdef AGGLOFIT_WITH_MPI
  if (packed.size() > INT_MAX) throw std::runtime_error("farm: a rank's results exceed 2 GB");
  const int n = static_cast<int>(packed.size());
  std::vector<int> counts(static_cast<std::size_t>(size)), displacements(static_cast<std::size_t>(size));
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  long long total = 0;
  for (int r = 0; r < size; ++r) {
    displacements[static_cast<std::size_t>(r)] = static_cast<int>(total);
    total += counts[static_cast<std::size_t>(r)];
  }
  if (total > INT_MAX) throw std::runtime_error("farm: the gathered results exceed 2 GB");
  std::string all(static_cast<std::size_t>(total), '\0');
  MPI_Allgatherv(packed.data(), n, MPI_BYTE, all.data(), counts.data(), displacements.data(), MPI_BYTE, MPI_COMM_WORLD);
  std::vector<std::vector<std::string>> out;
  for (int r = 0; r < size; ++r)
    out.push_back(Unpack(all.data() + displacements[static_cast<std::size_t>(r)],
                         static_cast<std::size_t>(counts[static_cast<std::size_t>(r)])));
  return out;
#else
  return {};
#endif
}

std::string Broadcast(const std::string& bytes, int root) {
  if (Size() == 1) return bytes;
#ifdef AGGLOFIT_WITH_MPI
  unsigned long long n = bytes.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, root, MPI_COMM_WORLD);
  if (n > INT_MAX) throw std::runtime_error("farm: a broadcast exceeds 2 GB");
  std::string out = rank == root ? bytes : std::string(n, '\0');
  MPI_Bcast(out.data(), static_cast<int>(n), MPI_BYTE, root, MPI_COMM_WORLD);
  return out;
#else
  return bytes;
#endif
}

std::vector<int> RoundRobin(std::size_t runs) {
  std::vector<int> owner(runs);
  for (std::size_t i = 0; i < runs; ++i) owner[i] = static_cast<int>(i % static_cast<std::size_t>(Size()));
  return owner;
}

std::vector<std::string> Spread(const std::vector<int>& owner, const Runner& run, const std::string& what) {
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < owner.size(); ++i)
    if (owner[i] == Rank()) mine.push_back(i);
  // Leading flag: '1' the results follow, '0' this rank's runner failed and its message follows.
  std::vector<std::string> sent;
  try {
    sent = run(mine);
    if (sent.size() != mine.size()) throw std::logic_error("farm: a runner returned the wrong number of results");
    sent.insert(sent.begin(), "1");
  } catch (const std::exception& e) {
    sent = {"0", e.what()};
  }
  const std::vector<std::vector<std::string>> all = AllGather(sent);
  std::vector<std::string> out(owner.size());
  std::vector<std::size_t> next(all.size(), 1);
  for (std::size_t r = 0; r < all.size(); ++r)
    if (all[r].empty() || all[r][0] != "1")
      throw std::runtime_error((Size() > 1 ? "rank " + std::to_string(r) + ": " : std::string()) +
                               (all[r].size() > 1 ? all[r][1] : "no result"));
  for (std::size_t i = 0; i < owner.size(); ++i) out[i] = all[static_cast<std::size_t>(owner[i])][next[static_cast<std::size_t>(owner[i])]++];
  static std::set<std::string> told;
  if (Rank() == 0 && Size() > 1 && !owner.empty()) {
    const std::set<int> busy(owner.begin(), owner.end());
    if (busy.size() < static_cast<std::size_t>(Size()) && told.insert(what).second)
      std::fprintf(stderr, "farm: %zu %s on %d ranks: rank(s) %s idle (fewer independent runs than ranks)\n",
                   owner.size(), what.c_str(), Size(), IdleRanks(busy).c_str());
  }
  return out;
}

}  // namespace agglofit::calibration::farm
