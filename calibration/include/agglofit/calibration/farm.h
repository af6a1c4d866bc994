#pragma once
// The evaluation farm: the one module that speaks MPI (no other file includes mpi.h). Every rank runs
// the same deterministic program, the optimiser included, so that all of them take the same
// decisions; only at the points where runs are independent (the tablets of an evaluation, the
// finite-difference points of a Jacobian, the packings prepared in a round) is the work spread, each
// run on one rank, and the results gathered in run order on every rank. What a rank gets back thus
// does not depend on the rank count. Rank 0 writes the logs, the tablet cache and the outputs; the
// other ranks write only into their scratch folder.
//
// Built without MPI (AGGLOFIT_MPI off), or run without mpirun, this is one rank: every call is local.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace agglofit::calibration::farm {

int Rank();     // 0 .. Size() - 1
int Size();     // 1 without MPI or without mpirun
bool IsRoot();  // rank 0: the rank that writes
bool Built();   // whether this build has MPI

// Starts MPI when the process was launched by mpirun or srun (and the build has MPI), and ends it at
// scope exit; main holds one. The other ranks' standard output goes to /dev/null from here on: rank 0
// prints for the job. Errors still reach the standard error of any rank through Fail().
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

// Reports an error that ends the command: on rank 0, or on another rank prefixed with its number,
// then, with several ranks, ends the whole job (the other ranks may be waiting for this one).
void Fail(const std::string& message);

// This rank's scratch folder (made on first use in the system's temporary folder; removed when the
// session ends). Only for ranks other than 0: rank 0 writes where the command says.
std::string ScratchDir();

// Every rank's byte strings, rank after rank. Collective: every rank calls it at the same point.
std::vector<std::vector<std::string>> AllGather(const std::vector<std::string>& mine);
// `bytes` of rank `root`, on every rank. Collective.
std::string Broadcast(const std::string& bytes, int root = 0);

// Independent runs spread over the ranks: run i on rank owner[i]. `run` gets the indices this rank
// owns (ascending) and returns one byte string per index; Spread returns every run's bytes in index
// order, on every rank. An exception thrown by `run` on any rank is thrown on every rank (as
// std::runtime_error naming that rank). With fewer runs than ranks, rank 0 says once per `what` which
// ranks stay idle. Collective.
using Runner = std::function<std::vector<std::string>(const std::vector<std::size_t>& mine)>;
std::vector<std::string> Spread(const std::vector<int>& owner, const Runner& run, const std::string& what);
// Run i on rank i % Size().
std::vector<int> RoundRobin(std::size_t runs);

}  // namespace agglofit::calibration::farm
