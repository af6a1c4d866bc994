#include "agglofit/engine/simulation.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "agglofit/engine/parallel.h"
#include "agglofit/engine/time_step_guard.h"
#include "detail/bond_batch.h"
#include "detail/bond_loads.h"
#include "detail/contact_batch.h"
#include "detail/gather_in_place.h"
#include "detail/pair_geometry.h"

namespace agglofit::engine {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
constexpr std::size_t kSumChunk = 1024;
// A sum of fewer items runs on one thread (a few microseconds; a team would cost more).
constexpr std::int64_t kParallelSumMin = 1 << 16;

// Particle-particle contacts over the slab schedule (see neighbour_list.h): forces and torques are
// added straight into f and t, which the caller has zeroed. Where the build has the vectors for it
// (AGGLOFIT_LANES, lanes.h) the touching pairs are evaluated kLanes at a time and added in the slab's
// order (detail/contact_batch.h); otherwise one at a time. Both give the same bits.
template <class Law>
void SlabPass(const Law& law, Particles& p, PairList& list, const Vec3* shifts, double dt,
              double max_overlap_fraction, std::uint32_t slab, std::uint32_t& bad) {
  const SlabSchedule& sched = list.schedule;
  detail::SlabAccumulator acc{p};
  const std::uint32_t begin = sched.start[slab], end = sched.start[slab + 1];
  const auto candidate = [&](std::uint32_t q) { return detail::CandidateOf(list, p, shifts, sched.pairs[q]); };
#if AGGLOFIT_LANES
  // Candidates eight at a time, then one at a time for the slab's last few; the touching ones are
  // evaluated as soon as kLanes of them queue.
  detail::ContactBatch batch;
  const auto drain = [&] {
    if (batch.Ready()) {
      detail::EvaluateContactBatch(law, p, list, batch, dt, max_overlap_fraction, acc, bad);
      batch.DropEvaluated();
    }
    if (batch.SeparatedFull()) batch.EraseSeparated(list);
  };
  std::uint32_t q = begin;
  for (; q + kLanes <= end; q += kLanes) {
    batch.AddEight(&sched.pairs[q], list, p, shifts);
    drain();
  }
  for (; q < end; ++q) {
    batch.Add(candidate(q));
    drain();
  }
  if (batch.count > 0) detail::EvaluateContactBatch(law, p, list, batch, dt, max_overlap_fraction, acc, bad);
  batch.EraseSeparated(list);
#else
  for (std::uint32_t q = begin; q < end; ++q) {
    const detail::Candidate c = candidate(q);
    if (!c.touching) {
      if (IsLive(list.history[c.k])) list.history[c.k] = ContactHistory{};
      continue;
    }
    const ContactGeometry g = detail::PairGeometry(p, c.i, c.j, c.d, std::sqrt(c.dist2), dt);
    if (g.delta > max_overlap_fraction * std::min(c.ri, c.rj)) bad = std::min(bad, c.ri <= c.rj ? c.i : c.j);  // name the smaller
    const ContactResult r = law.Evaluate(g, list.history[c.k]);
    acc.Add(c.i, c.j, r.force_on_j, r.torque_i, r.torque_j);
  }
#endif
  acc.Flush();
}

template <class Law>
std::uint32_t PairForces(const Law& law, Particles& p, PairList& list, const Vec3* shifts, double dt,
                         double max_overlap_fraction, int team) {
  std::uint32_t bad = kNone;
  const std::vector<std::uint32_t>& strip = list.schedule.strip_start;
  const auto strips = static_cast<std::int64_t>(strip.size()) - 1;
#pragma omp parallel num_threads(strips > 1 ? TeamFor(static_cast<std::int64_t>(list.size()), team) : 1) reduction(min : bad)
  {
    // Static: a thread takes a contiguous run of strips, i.e. of particle indices, the same run the
    // per-particle loops give it, so forces and velocities stay in that core's cache.
#pragma omp for schedule(static)
    for (std::int64_t k = 0; k < strips; ++k)
      for (std::uint32_t slab = strip[k]; slab + 1 < strip[k + 1]; ++slab)
        SlabPass(law, p, list, shifts, dt, max_overlap_fraction, slab, bad);
    // implicit barrier: the seams run once every strip's interior is done
#pragma omp for schedule(static)
    for (std::int64_t k = 0; k < strips; ++k)
      SlabPass(law, p, list, shifts, dt, max_overlap_fraction, strip[k + 1] - 1, bad);
  }
  return bad;
}

#if AGGLOFIT_LANES
// The bond pass without extensions, kLanes bonds at a time (detail/bond_batch.h): the same bits.
std::size_t BondForcesInLanes(Particles& p, Bonds& b, const Vec3* shifts, double dt, int team) {
  const auto n = static_cast<std::int64_t>(p.size());
  const bool store_j = !b.force_on_j.empty();
  std::size_t broken = 0;
#pragma omp parallel num_threads(TeamFor(n, team)) reduction(+ : broken)
  {
    detail::BondBatch batch;
    detail::BondAccumulator acc{p};
#pragma omp for schedule(static) nowait
    for (std::int64_t ii = 0; ii < n; ++ii) {
      const auto i = static_cast<std::uint32_t>(ii);
      const std::uint32_t begin = b.index.start[i], end = b.index.start[i + 1];
      if (begin == end) continue;
      bool any_intact = false;
      for (std::uint32_t k = begin; k < end; ++k) {
        if (store_j) {
          b.force_on_j[k].setZero();
          b.torque_j[k].setZero();
        }
        if (!b.intact[k]) continue;
        any_intact = true;
        batch.Add(k, i, b.second[k]);
        if (batch.Full()) broken += detail::AdvanceBondBatch(p, b, batch, shifts, dt, acc);
      }
      if (!any_intact) {  // as one bond at a time: its zero sum is added all the same
        p.f(i) += Vec3::Zero();
        p.t(i) += Vec3::Zero();
      }
    }
    if (batch.count > 0) broken += detail::AdvanceBondBatch(p, b, batch, shifts, dt, acc);
    acc.Flush();
  }
  return broken;
}
#endif

// Parallel bonds, looping over i like the contacts; adds the i side to f[i], t[i]. Returns the
// number of bonds that broke in this step (marked in broke_now).
// A bond whose stress has passed its strength breaks unless an extension keeps it; extensions may
// add loads to an intact bond (bond_hooks.h).
std::size_t BondForces(const BondModel& model, Particles& p, Bonds& b, const Vec3* shifts, double dt, int team) {
#if AGGLOFIT_LANES
  if (model.hooks.empty()) return BondForcesInLanes(p, b, shifts, dt, team);
#endif
  const auto n = static_cast<std::int64_t>(p.size());
  const bool store_j = !b.force_on_j.empty();
  std::size_t broken = 0;
#pragma omp parallel for num_threads(TeamFor(n, team)) schedule(static) reduction(+ : broken)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::uint32_t>(ii);
    const std::uint32_t begin = b.index.start[i], end = b.index.start[i + 1];
    if (begin == end) continue;
    const Vec3 vi = p.v(i), wi = p.w(i);
    const double ri = p.r(i);
    Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
    for (std::uint32_t k = begin; k < end; ++k) {
      if (store_j) {
        b.force_on_j[k].setZero();
        b.torque_j[k].setZero();
      }
      if (!b.intact[k]) continue;
      const std::uint32_t j = b.second[k];
      const Vec3 n_ij = detail::BondNormal(p, b, k, p.x(j), shifts);
      const double rj = p.r(j);
      const Vec3 wj = p.w(j);
      const Vec3 v_rel = p.v(j) - vi - (ri * wi + rj * wj).cross(n_ij);
      ContactResult c;
      ParallelBondState& bond = b.state[k];
      BondBreak brk = UpdateParallelBond(bond.Strength(), n_ij, v_rel, wj - wi, ri, rj, dt, bond, c);
      if (brk != BondBreak::kNone && !model.hooks.empty()) {
        bool breaks = true;
        for (const auto& hook : model.hooks) breaks = hook->OnStrengthReached(bond, brk) && breaks;
        if (!breaks) {
          brk = BondBreak::kNone;
          ParallelBondLoads(n_ij, ri, rj, bond, c);
        }
      }
      if (brk != BondBreak::kNone) {
        b.intact[k] = 0;
        b.broke_now[k] = static_cast<std::uint8_t>(brk);
        ++broken;
        continue;
      }
      if (!model.hooks.empty()) {
        const BondKinematics kin{n_ij, v_rel, wj - wi, ri, rj, dt};
        for (const auto& hook : model.hooks) hook->AddLoads(kin, bond, c);
      }
      fi -= c.force_on_j;
      ti += c.torque_i;
      if (store_j) {
        b.force_on_j[k] = c.force_on_j;
        b.torque_j[k] = c.torque_j;
      }
    }
    p.f(i) += fi;
    p.t(i) += ti;
  }
  return broken;
}

// The force on one wall from its contacts, which the threads found in particle order over their
// static ranges (thread t's range precedes thread t+1's). It is summed in OrderedSum's chunks and
// order over a per-particle array that is zero off the wall, and has its bits: a sum that starts at
// +0 never becomes -0, so the zeros it skips would have left it exactly as it is.
Vec3 WallForce(const std::vector<std::vector<std::vector<WallTouch>>>& touches, std::size_t wall) {
  Vec3 total = Vec3::Zero(), chunk_sum = Vec3::Zero();
  std::size_t chunk = 0;
  for (const auto& per_wall : touches)
    for (const WallTouch& t : per_wall[wall]) {
      const std::size_t c = t.particle / kSumChunk;
      if (c != chunk) {
        total += chunk_sum;
        chunk_sum = Vec3::Zero();
        chunk = c;
      }
      chunk_sum += t.force;
    }
  return total + chunk_sum;
}

// Per particle: the j sides of the bonds in fixed order (recomputed from their records unless the
// bond pass stored them), the walls, gravity, drag; then the closing half kick of velocity Verlet
// (kick = dt/2; 0 for a plain force evaluation).
template <class WallLaw>
std::uint32_t ParticleForces(const WallLaw& wall_law, const Model& model, State& s,
                             std::vector<std::vector<std::vector<WallTouch>>>& touches, double kick, int team) {
  Particles& p = s.particles;
  const Bonds& bonds = s.bonds;
  const bool with_bonds = bonds.formed, stored_j_sides = !bonds.force_on_j.empty();
  const auto n = static_cast<std::int64_t>(p.size());
  std::vector<std::size_t> active;
  for (std::size_t w = 0; w < s.walls.size(); ++w)
    if (s.walls[w].active) active.push_back(w);
  const double dt = model.dt, frac = model.max_overlap_fraction;
  std::uint32_t bad = kNone;
  Vec3 shifts[27];
  ImageShifts(s.domain, shifts);
  const int threads = TeamFor(n, team);
  if (touches.size() < static_cast<std::size_t>(threads)) touches.resize(static_cast<std::size_t>(threads));
  for (auto& per_wall : touches) {
    per_wall.resize(active.size());
    for (auto& list : per_wall) list.clear();
  }
#pragma omp parallel num_threads(threads) reduction(min : bad)
  {
    std::vector<std::vector<WallTouch>>& mine = touches[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(static)
    for (std::int64_t ii = 0; ii < n; ++ii) {
      const auto i = static_cast<std::uint32_t>(ii);
      Vec3 f = p.f(i), t = p.t(i);
      if (with_bonds) {
        const std::uint32_t q_end = bonds.index.incoming_start[i + 1];
        if (stored_j_sides) {
          for (std::uint32_t q = bonds.index.incoming_start[i]; q < q_end; ++q) {
            const std::uint32_t k = bonds.index.incoming[q];
            f += bonds.force_on_j[k];
            t += bonds.torque_j[k];
          }
        } else {
          const Vec3 xi = p.x(i);
          const double ri = p.r(i);
          for (std::uint32_t q = bonds.index.incoming_start[i]; q < q_end; ++q) {
            const std::uint32_t k = bonds.index.incoming[q];
            if (!bonds.intact[k]) continue;
            Vec3 fk, tk;
            detail::RecordLoadsOnJ(p, bonds, k, xi, ri, shifts, fk, tk);
            f += fk;
            t += tk;
          }
        }
      }
      for (std::size_t a = 0; a < active.size(); ++a) {
        Wall& wall = s.walls[active[a]];
        ContactGeometry g;
        if (!WallOverlap(wall, p.x(i), p.r(i), g.delta, g.n)) {
          if (IsLive(wall.history[i])) wall.history[i] = ContactHistory{};
          continue;
        }
        if (g.delta > frac * p.r(i)) bad = std::min(bad, i);
        // The contact point is the middle of the overlap, as for a pair (the limit of an infinite
        // radius j). A widening cylinder's surface moves along the outward normal g.n.
        g.r_i = p.r(i) - 0.5 * g.delta;
        g.v_rel = wall.velocity + wall.radial_speed * g.n - p.v(i) - g.r_i * p.w(i).cross(g.n);
        g.w_rel = p.w(i);
        g.r_j = 0.0;
        g.r_eff = p.r(i);
        g.m_eff = p.m(i);
        g.inv_I_i = p.inv_I(i);
        g.inv_I_j = 0.0;
        g.dt = dt;
        const ContactResult c = wall_law.Evaluate(g, wall.history[i]);
        f -= c.force_on_j;
        t += c.torque_i;
        mine[a].push_back({i, c.force_on_j});
      }
      f += p.m(i) * model.gravity;
      if (model.viscous_drag > 0.0) f -= model.viscous_drag * p.v(i);
      p.f(i) = f;
      p.t(i) = t;
      Motion& mo = p.motion[i];
      mo.v += (kick * mo.inv_m) * f;
      mo.w += (kick * mo.inv_I) * t;
      if (!(std::isfinite(f.squaredNorm()) && std::isfinite(p.x(i).squaredNorm()) &&
            std::isfinite(p.v(i).squaredNorm()) && std::isfinite(p.w(i).squaredNorm())))
        bad = std::min(bad, i | 0x80000000u);  // high bit: not finite (takes precedence below)
    }
  }
  for (std::size_t a = 0; a < active.size(); ++a) s.walls[active[a]].force = WallForce(touches, a);
  return bad;
}

}  // namespace

Vec3 OrderedSum(const std::vector<Vec3>& a, int team) {
  if (team <= 0) team = omp_get_max_threads();
  const std::size_t chunks = (a.size() + kSumChunk - 1) / kSumChunk;
  std::vector<Vec3> partial(chunks, Vec3::Zero());
#pragma omp parallel for num_threads(TeamFor(static_cast<std::int64_t>(a.size()), team, kParallelSumMin)) schedule(static)
  for (std::size_t c = 0; c < chunks; ++c) {
    Vec3 s = Vec3::Zero();
    for (std::size_t k = c * kSumChunk; k < std::min(a.size(), (c + 1) * kSumChunk); ++k) s += a[k];
    partial[c] = s;
  }
  Vec3 total = Vec3::Zero();
  for (const Vec3& s : partial) total += s;
  return total;
}

double OrderedSum(const std::vector<double>& a, int team) {
  if (team <= 0) team = omp_get_max_threads();
  const std::size_t chunks = (a.size() + kSumChunk - 1) / kSumChunk;
  std::vector<double> partial(chunks, 0.0);
#pragma omp parallel for num_threads(TeamFor(static_cast<std::int64_t>(a.size()), team, kParallelSumMin)) schedule(static)
  for (std::size_t c = 0; c < chunks; ++c) {
    double s = 0.0;
    for (std::size_t k = c * kSumChunk; k < std::min(a.size(), (c + 1) * kSumChunk); ++k) s += a[k];
    partial[c] = s;
  }
  double total = 0.0;
  for (double s : partial) total += s;
  return total;
}

Simulation::Simulation(Model model, State state) : model_(std::move(model)), state_(std::move(state)) {
  CheckModel();
  for (Wall& w : state_.walls) {
    if (w.active) w.history.resize(state_.particles.size());
    else std::vector<ContactHistory>().swap(w.history);  // as RemoveWall leaves it
  }
  if (state_.x_at_build.size() != state_.particles.size()) {
    // No neighbour list for these particles yet: the first step builds it and evaluates the forces.
    state_.x_at_build.clear();
    state_.forces_valid = false;
  }
}

void Simulation::CheckModel() const {
  if (!(model_.dt > 0.0)) throw TimeStepError("time step must be positive, got " + std::to_string(model_.dt));
  const StabilityBound bound = ComputeStabilityBound(model_, state_);
  if (model_.dt > bound.dt && !model_.allow_dt_above_bound) {
    std::ostringstream msg;
    msg.precision(3);
    msg << "time step " << model_.dt << " s is above the stability bound " << bound.dt << " s (set by the "
        << bound.limiting << "); use a time step of at most " << bound.dt << " s";
    throw TimeStepError(msg.str());
  }
}

void Simulation::SetModel(Model model) {
  model_ = std::move(model);
  CheckModel();
}

std::size_t Simulation::AddWall(Wall w) {
  w.history.assign(state_.particles.size(), ContactHistory{});
  state_.walls.push_back(std::move(w));
  return state_.walls.size() - 1;
}

void Simulation::RemoveWall(std::size_t wall) {
  Wall& w = state_.walls.at(wall);
  w.active = false;
  w.force.setZero();
  // A removed wall touches nothing again: its per-particle histories are freed, not zeroed.
  std::vector<ContactHistory>().swap(w.history);
}

bool Simulation::NeedsRebuild(double max_displacement2) const {
  if (state_.x_at_build.size() != state_.particles.size()) return true;
  if (model_.rebuild_every > 0 && state_.steps_since_build >= model_.rebuild_every) return true;
  const double half_skin = 0.5 * model_.skin;
  return max_displacement2 > half_skin * half_skin;
}

// Re-sorts the particles by grid cell; the walls' histories, the bonds and the live contacts the
// pair list holds (KeepLiveOnly) follow the new numbering. Every array is permuted in place.
void Simulation::ReorderParticles() {
  Particles& p = state_.particles;
  const std::vector<std::uint32_t> order = CellOrder(p, state_.domain, model_.skin);
  std::vector<std::uint32_t> new_index_of_old(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) new_index_of_old[order[k]] = static_cast<std::uint32_t>(k);
  p.Permute(order);
  PermuteWallHistories(order);
  state_.pairs.RenameLive(new_index_of_old);
  if (state_.bonds.size()) state_.bonds.Remap(new_index_of_old, p.size());
}

// The walls' per-particle histories follow a new order (or a selection) of the particles.
void Simulation::PermuteWallHistories(const std::vector<std::uint32_t>& order) {
  for (Wall& w : state_.walls) {
    if (!w.history.empty()) detail::Reorder(order, w.history);  // empty: a removed wall
  }
}

std::size_t Simulation::RemoveParticles(const std::vector<std::uint8_t>& remove) {
  if (state_.bonds.formed) throw std::logic_error("particles cannot be removed once bonds exist");
  Particles& p = state_.particles;
  std::vector<std::uint32_t> order, new_index_of_old(p.size(), kNone);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!remove[i]) {
      new_index_of_old[i] = static_cast<std::uint32_t>(order.size());
      order.push_back(static_cast<std::uint32_t>(i));
    }
  const std::size_t removed = p.size() - order.size();
  if (removed == 0) return 0;
  PairList& pairs = state_.pairs;
  bool touched = false;
  if (state_.x_at_build.size() == p.size()) {
    // The contacts of removed particles are cleared, so that KeepLiveOnly drops them.
    for (std::size_t k = 0; k < pairs.size(); ++k)
      if ((remove[pairs.first[k]] || remove[pairs.second[k]]) && IsLive(pairs.history[k])) {
        pairs.history[k] = ContactHistory{};
        touched = true;
      }
    pairs.KeepLiveOnly();
  } else {
    pairs = PairList{};  // a list of other particles: nothing to carry over
  }
  pairs.RenameLive(new_index_of_old);  // the renumbering keeps the order, so i < j stays
  p.Permute(order);
  PermuteWallHistories(order);
  WrapPositions(p, state_.domain);
  RebuildPairList(p, state_.domain, model_.skin, pairs);
  KeepBuildPositions();
  ++state_.list_builds;
  state_.steps_since_build = 0;
  // If the removed particles touched nothing, the others' forces are unchanged and stay valid
  // (re-evaluating them would advance their tangential springs a second time). Otherwise the next
  // step re-evaluates them, at the cost of that one extra increment for the remaining pairs.
  if (touched) state_.forces_valid = false;
  return removed;
}

void Simulation::RebuildNeighbours() {
  Particles& p = state_.particles;
  WrapPositions(p, state_.domain);
  const bool reorder =
      model_.reorder_every_builds > 0 && state_.list_builds % static_cast<std::uint64_t>(model_.reorder_every_builds) == 0;
  // The live contacts stay in the list's storage, which then takes the new list.
  state_.pairs.KeepLiveOnly();
  if (reorder) ReorderParticles();
  RebuildPairList(p, state_.domain, model_.skin, state_.pairs, team_);
  if (state_.bonds.size() && state_.domain.AnyPeriodic()) {
    // Wrapping moved particles by whole periods: choose each bond's image by the nearest copy.
    Bonds& b = state_.bonds;
    const Vec3 len = state_.domain.Length();
    for (std::size_t k = 0; k < b.size(); ++k) {
      const Vec3 d = p.x(b.second[k]) - p.x(b.first[k]);
      int o[3];
      for (int a = 0; a < 3; ++a)
        o[a] = state_.domain.periodic[a] ? -static_cast<int>(std::lround(d[a] / len[a])) : 0;
      b.image[k] = static_cast<std::uint8_t>((o[0] + 1) * 9 + (o[1] + 1) * 3 + (o[2] + 1));
    }
  }
  KeepBuildPositions();
  ++state_.list_builds;
  state_.steps_since_build = 0;
}

// In place: a fresh copy would hold two position arrays at once.
void Simulation::KeepBuildPositions() {
  const Particles& p = state_.particles;
  state_.x_at_build.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) state_.x_at_build[i] = p.x(i);
}

StepStatus Simulation::ComputeForces(double kick) {
  Particles& p = state_.particles;
  // f and t are zero here: Step clears them in the drift loop, EvaluateForces before calling.
  Vec3 shifts[27];
  ImageShifts(state_.domain, shifts);
  const std::uint32_t bad_overlap = std::visit(
      [&](const auto& law) {
        return PairForces(law, p, state_.pairs, shifts, model_.dt, model_.max_overlap_fraction, team_);
      },
      model_.particle_contact);
  if (state_.bonds.formed) {
    Bonds& b = state_.bonds;
    // The j sides are stored for extensions whose loads the record does not hold (bond_hooks.h), and
    // while they are small (Model::stored_bond_j_sides_max_bytes).
    const std::size_t j_side_bytes = b.size() * 2 * sizeof(Vec3);
    if (model_.bond.HooksAddLoads() || j_side_bytes <= model_.stored_bond_j_sides_max_bytes) {
      if (b.force_on_j.size() != b.size()) {
        b.force_on_j.assign(b.size(), Vec3::Zero());
        b.torque_j.assign(b.size(), Vec3::Zero());
      }
    } else if (!b.force_on_j.empty()) {
      b.force_on_j = {};
      b.torque_j = {};
    }
    const std::size_t broken =
        BondForces(model_.bond, p, b, shifts, model_.dt, team_);
    if (broken) {
      for (std::size_t k = 0; k < b.size(); ++k) {
        if (!b.broke_now[k]) continue;
        const std::uint32_t i = b.first[k], j = b.second[k];
        const Vec3 centre = p.x(i) + 0.5 * (p.x(j) + shifts[b.image[k]] - p.x(i));
        b.breaks.push_back({p.id[i], p.id[j], centre, state_.time, state_.step,
                            static_cast<BondBreak>(b.broke_now[k])});
        b.broke_now[k] = 0;
      }
    }
  }
  const std::uint32_t bad_particle = std::visit(
      [&](const auto& law) { return ParticleForces(law, model_, state_, wall_touches_, kick, team_); },
      model_.wall_contact);
  state_.forces_valid = true;

  StepStatus status;
  status.step = state_.step;
  if (bad_particle != kNone && (bad_particle & 0x80000000u)) {
    const std::uint32_t i = bad_particle & 0x7fffffffu;
    status.code = StepStatus::Code::kNotFinite;
    status.particle_id = p.id[i];
    std::ostringstream m;
    m << "non-finite position, velocity or force of particle " << p.id[i] << " at step " << state_.step;
    status.message = m.str();
  } else if (bad_overlap != kNone || bad_particle != kNone) {
    const std::uint32_t i = std::min(bad_overlap, bad_particle);
    status.code = StepStatus::Code::kRunawayOverlap;
    status.particle_id = p.id[i];
    std::ostringstream m;
    m << "runaway overlap: particle " << p.id[i] << " overlaps a neighbour or wall by more than "
      << model_.max_overlap_fraction << " of the smaller radius at step " << state_.step
      << (model_.max_overlap_fraction >= 2.0 ? " (it is being pushed through)" : "")
      << " (time step too large or loading too fast?)";
    status.message = m.str();
  }
  return status;
}

StepStatus Simulation::EvaluateForces() {
  ChooseTeam();
  if (state_.x_at_build.size() != state_.particles.size()) RebuildNeighbours();
  Particles& p = state_.particles;
  std::fill(p.load.begin(), p.load.end(), Load{Vec3::Zero(), Vec3::Zero()});
  return ComputeForces(0.0);
}

StepStatus Simulation::Step() {
  if (!state_.forces_valid) {
    StepStatus s = EvaluateForces();
    if (!s.ok()) return s;
  }
  ChooseTeam();
  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t builds = state_.list_builds;
  StepStatus status = Advance();
  if (governor_ && !nested_)
    governor_->StepDone(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                        state_.list_builds != builds);
  return status;
}

// The team of this step's parallel loops (thread_governor.h); one thread inside another parallel
// region (tablets run one per thread), where a nested team would not run anyway.
void Simulation::ChooseTeam() {
  nested_ = omp_in_parallel() != 0;
  if (nested_) {
    team_ = 1;
    return;
  }
  if (!governor_)
    governor_.emplace(omp_get_max_threads(),
                      AdaptiveThreads() && static_cast<std::int64_t>(state_.particles.size()) >= kParallelMin);
  team_ = governor_->team();
}

std::vector<TeamUse> Simulation::ThreadUse() const { return governor_ ? governor_->Use() : std::vector<TeamUse>{}; }

std::vector<MemoryItem> Simulation::MemoryUse() const {
  std::vector<MemoryItem> items = StateMemory(state_);
  std::size_t touches = 0, wall_touch_bytes = AllocatedBytes(wall_touches_);
  for (const auto& per_wall : wall_touches_) {
    wall_touch_bytes += AllocatedBytes(per_wall);
    for (const auto& list : per_wall) {
      wall_touch_bytes += AllocatedBytes(list);
      touches += list.size();
    }
  }
  items.push_back({"walls' contacts (scratch)", wall_touch_bytes, touches, "contact"});
  items.push_back({"list build's candidate buffers (scratch)", PairListBuildScratchBytes(), state_.pairs.size(), "candidate"});
  return items;
}

StepStatus Simulation::Advance() {
  Particles& p = state_.particles;
  const double dt = model_.dt, h = 0.5 * model_.dt;
  const auto n = static_cast<std::int64_t>(p.size());
  double max_d2 = 0.0;
#pragma omp parallel for num_threads(TeamFor(n, team_)) schedule(static) reduction(max : max_d2)
  for (std::int64_t i = 0; i < n; ++i) {
    p.v(i) += (h * p.inv_m(i)) * p.f(i);
    p.w(i) += (h * p.inv_I(i)) * p.t(i);
    p.x(i) += dt * p.v(i);
    p.f(i).setZero();
    p.t(i).setZero();
    max_d2 = std::max(max_d2, (p.x(i) - state_.x_at_build[i]).squaredNorm());
  }
  for (Wall& w : state_.walls)
    if (w.active) {
      w.point += dt * w.velocity;
      w.radius += dt * w.radial_speed;
    }
  state_.time += dt;
  ++state_.step;
  ++state_.steps_since_build;
  if (NeedsRebuild(max_d2)) RebuildNeighbours();
  return ComputeForces(h);
}

StepStatus Simulation::Run(std::int64_t n) {
  StepStatus s;
  for (std::int64_t k = 0; k < n; ++k) {
    s = Step();
    if (!s.ok()) return s;
  }
  return s;
}

}  // namespace agglofit::engine
