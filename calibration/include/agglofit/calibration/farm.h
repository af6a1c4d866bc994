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
//
// A run that is itself a farm user (a gap-check case: making its lab data and diagnosing it) can be
// given whole to one rank: while a Local scope lives, the farm is that rank alone (see Local).
//
// A run that fails is not retried: the engine is deterministic, so the same tablet at the same
// parameters fails again on any rank; its point is infeasible instead (objective.h). A rank that dies
// ends the job (MPI has no survivors), and the rerun resumes from the logs.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace agglofit::calibration::farm {

int Rank();     // 0 .. Size() - 1 (0 under a Local scope)
int Size();     // 1 without MPI or without mpirun (1 under a Local scope)
bool IsRoot();  // rank 0: the rank that writes
bool Built();   // whether this build has MPI

// The job's ranks, whatever the scope: this process's rank among them, and their number.
int WorldRank();
int WorldSize();
// The job's rank of rank `rank` of the current farm: `rank` itself, or under a Local scope this
// process's (a run's report names the rank it really ran on).
int WorldRankOf(int rank);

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

// While it lives, the farm is this rank alone: Size() is 1, Rank() 0 and IsRoot() true, Spread runs
// every run here and AllGather and Broadcast return this rank's bytes, so the code it calls runs as a
// one-rank job would, with no collective call that the other ranks would have to join. That code
// writes where it is told: on a rank other than 0 of the job, its caller must give it paths in
// ScratchDir(). ScratchDir(), Fail() and the World functions keep the job's rank. Scopes nest.
class Local {
 public:
  Local();
  ~Local();
  Local(const Local&) = delete;
  Local& operator=(const Local&) = delete;
};

// This rank's scratch folder (made on first use in the system's temporary folder; removed when the
// session ends). Only for ranks other than 0 of the job: rank 0 writes where the command says.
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
