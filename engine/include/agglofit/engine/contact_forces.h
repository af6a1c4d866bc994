#pragma once
// The forces of the current contacts and bonds, for measurements (Eq. 12 stress, mean |f_n|,
// coordination numbers). Contact forces are evaluated by the model's law on a copy of each history,
// so measuring never changes the state or the trajectory.
#include <functional>

#include "agglofit/engine/model.h"
#include "agglofit/engine/state.h"

namespace agglofit::engine {

struct PairForce {
  std::uint32_t i, j;  // particle indices
  Vec3 branch;         // x_j (periodic image) - x_i [m]
  Vec3 point;          // contact point, or bond centre [m]
  Vec3 force_on_j;     // [N]; the force on i is its negative
  double fn;           // normal component along i -> j, > 0 compression [N]
};

// Every touching particle pair, with the force the law gives for the current positions and velocities.
void VisitContactForces(const Model& model, const State& state, const std::function<void(const PairForce&)>& visit);
// Every intact bond, with the force it exerts at the current positions (between steps: that of its
// last evaluation).
void VisitBondForces(const State& state, const std::function<void(const PairForce&)>& visit);

// The same by chunks, the chunks side by side on `team` threads (0: the OpenMP limit): a chunk is
// kVisitChunk consecutive candidates of the pair list (or bonds), and visit(chunk, pair) is called
// for its pairs in their order, on one thread. A sum kept per chunk and added up in chunk order has
// the same bits on any team. visit must be safe to call for different chunks at once.
inline constexpr std::size_t kVisitChunk = 4096;
std::size_t VisitChunks(std::size_t items);
void VisitContactForcesByChunk(const Model& model, const State& state,
                               const std::function<void(std::size_t, const PairForce&)>& visit, int team = 0);
void VisitBondForcesByChunk(const State& state, const std::function<void(std::size_t, const PairForce&)>& visit,
                            int team = 0);

}  // namespace agglofit::engine
