#include "agglofit/calibration/objective.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <variant>

#include "agglofit/calibration/curve_csv.h"
#include "agglofit/calibration/farm.h"
#include "agglofit/engine/file_lock.h"
#include "agglofit/engine/file_publish.h"
#include "agglofit/engine/observables.h"
#include "agglofit/protocol/bonded_stage.h"
#include "agglofit/protocol/stage_settings.h"

namespace agglofit::calibration {

using namespace agglofit::engine;
using namespace agglofit::protocol;

namespace {

std::string Hex(std::uint64_t h) {
  std::ostringstream s;
  s << std::hex << h;
  return s.str();
}

std::string Fingerprint(const std::string& text) { return Hex(Fnv1a(text.data(), text.size())); }

}  // namespace

namespace {

// Where a tablet of the scenario and seed lives in a cache folder, and the key it is filed under.
struct TabletPlace {
  std::string dir, checkpoint;
  nlohmann::json key;
};

TabletPlace PlaceOf(const nlohmann::json& scenario, std::uint64_t seed, const std::string& cache_dir) {
  nlohmann::json j = scenario;
  ApplyOverride(j, "sample.seed=" + std::to_string(seed));
  const Scenario sc = ParseScenario(j);
  // The key: what the first four stages read (stage_settings.h), not the bonds or the platens.
  nlohmann::json key = WithoutBondedStageSettings(sc.resolved);
  // Bumped when the protocol's stages 1-4 change behaviour, so older cached tablets are not reused.
  key["tablet_protocol_revision"] = 3;
  const std::string dir = cache_dir + "/tablet_" + Fingerprint(key.dump());
  return {dir, CheckpointPath(dir, Stage::kRelaxation), std::move(key)};
}

// The lock of a cache entry, waited for while another process prepares the entry.
std::optional<FileLock> LockEntry(const std::string& dir, const ProtocolOptions::Progress& progress) {
  std::filesystem::create_directories(dir);
  const std::string lock = dir + "/.lock";
  std::optional<FileLock> entry;
  entry.emplace(lock, FileLock::Mode::kTry);
  if (!entry->held()) {
    const long pid = FileLock::HolderPid(lock);
    if (progress)
      progress({"filling", 0, "waiting for " + (pid > 0 ? "pid " + std::to_string(pid) : std::string("another process")) +
                                  ", which prepares " + dir, -1.0, 0.0});
    entry.emplace(lock, FileLock::Mode::kWait);
  }
  return entry;
}

// Prepares the tablet in cache_dir (or finds it there); returns its checkpoint's path. `stop` ends the
// run with Interrupted (ProtocolOptions::stop).
std::string PrepareIn(const nlohmann::json& scenario, std::uint64_t seed, const std::string& cache_dir,
                      const ProtocolOptions::Progress& progress, const std::function<bool()>& stop = {}) {
  const TabletPlace place = PlaceOf(scenario, seed, cache_dir);
  // One preparer per entry: a second process (or thread) waits here, then reuses the tablet.
  const std::optional<FileLock> entry = LockEntry(place.dir, progress);
  if (std::filesystem::exists(place.checkpoint)) {
    try {
      (void)ReadProtocolCheckpoint(place.checkpoint);
      return place.checkpoint;
    } catch (const std::exception& e) {
      // A tablet this build cannot read (an older format, a damaged file) is made again.
      if (progress) progress({"relaxation", 0, std::string("rebuilding the cached tablet: ") + e.what(), -1.0, 0.0});
    }
  }
  if (progress) progress({"filling", 0, "preparing " + place.dir, -1.0, 0.0});
  nlohmann::json j = scenario;
  ApplyOverride(j, "sample.seed=" + std::to_string(seed));
  ProtocolOptions opt;
  opt.checkpoint_dir = place.dir;
  opt.last_stage = Stage::kRelaxation;
  opt.progress = progress;
  opt.stop = stop;
  RunProtocol(ParseScenario(j), opt);
  PublishFile(place.dir + "/tablet.json", place.key.dump(2) + "\n");
  return place.checkpoint;
}

std::vector<std::uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}


std::string Cbor(const nlohmann::json& j) {
  const std::vector<std::uint8_t> v = nlohmann::json::to_cbor(j);
  return {v.begin(), v.end()};
}

nlohmann::json FromCbor(const std::string& s) { return nlohmann::json::from_cbor(s.begin(), s.end()); }

// A request to stop the preparations of a round: the calling thread asks `interrupted` (at most every
// 50 ms) and raises the flag that every thread's run reads.
class StopFlag {
 public:
  explicit StopFlag(const std::function<bool()>& interrupted) : interrupted_(interrupted) {}
  bool raised() const { return raised_.load(std::memory_order_relaxed); }
  // On the calling thread only. What `interrupted` throws is kept for Rethrow (no exception may
  // leave an OpenMP region) and stops the round too.
  bool Poll() {
    if (raised() || !interrupted_) return raised();
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(50)) return false;
    last_ = now;
    try {
      if (interrupted_()) raised_ = true;
    } catch (...) {
      error_ = std::current_exception();
      raised_ = true;
    }
    return raised();
  }
  // After the round: what `interrupted` threw, or Interrupted if it said stop.
  void Rethrow(const std::string& what) const {
    if (error_) std::rethrow_exception(error_);
    if (raised()) throw Interrupted(what + " interrupted");
  }

 private:
  const std::function<bool()>& interrupted_;
  std::atomic<bool> raised_{false};
  std::chrono::steady_clock::time_point last_{};
  std::exception_ptr error_;
};

// The tablets of `seeds`, one preparation each, spread over the ranks: a seed rank 0 has in its cache
// stays on rank 0, the others go round the ranks. A seed whose stages 1-4 fail gives its ProtocolError's
// message instead of a tablet. `interrupted`: PrepareTablets.
std::vector<std::variant<Tablet, std::string>> PrepareSeeds(const nlohmann::json& scenario,
                                                            const std::vector<std::uint64_t>& seeds,
                                                            const std::string& cache_dir,
                                                            const ProtocolOptions::Progress& progress,
                                                            const std::function<bool()>& interrupted = {}) {
  const std::size_t n = seeds.size();
  std::vector<TabletPlace> places;  // on every rank: a scenario that is refused, is refused on all
  for (std::uint64_t seed : seeds) places.push_back(PlaceOf(scenario, seed, cache_dir));
  std::string cached(n, '0');
  if (farm::IsRoot())
    for (std::size_t i = 0; i < n; ++i)
      if (std::filesystem::exists(places[i].checkpoint)) cached[i] = '1';
  cached = farm::Broadcast(cached);
  std::vector<int> owner(n);
  for (std::size_t i = 0, k = 0; i < n; ++i) owner[i] = cached[i] == '1' ? 0 : static_cast<int>(k++ % static_cast<std::size_t>(farm::Size()));
  // Rank 0 prepares into the cache, the others into their scratch folders.
  const std::string dir = farm::IsRoot() ? cache_dir : farm::ScratchDir() + "/tablets";
  StopFlag stop(interrupted);
  const std::string what = "the preparation of " + std::to_string(n) + " tablet(s)";
  const farm::Runner run = [&](const std::vector<std::size_t>& mine) {
    std::vector<std::string> out(mine.size());
    std::vector<std::exception_ptr> errors(mine.size());  // anything else: no exception may leave an OpenMP region
    const auto prepare = [&](std::size_t j, const std::function<bool()>& stopped, const ProtocolOptions::Progress& report) {
      try {
        try {
          if (stopped()) throw Interrupted(what + " interrupted");
          const std::string ckpt = PrepareIn(scenario, seeds[mine[j]], dir, report, stopped);
          out[j] = Cbor({{"checkpoint", nlohmann::json::binary(ReadBytes(ckpt))}});
        } catch (const ProtocolError& e) {
          out[j] = Cbor({{"failure", e.what()}});
        }
      } catch (...) {
        errors[j] = std::current_exception();
      }
    };
    const std::size_t side = RunsOnePerThread(mine.size());
    if (side > 1) {
      std::atomic<std::size_t> finished{0};
#pragma omp parallel
      {
        // The calling thread is the team's thread 0: it alone asks `interrupted` (a Python interpreter
        // answers only there); the others read the flag it raises.
        const bool caller = omp_get_thread_num() == 0;
        const std::function<bool()> stopped = caller ? std::function<bool()>([&] { return stop.Poll(); })
                                                     : std::function<bool()>([&] { return stop.raised(); });
#pragma omp for schedule(dynamic, 1) nowait
        for (std::size_t j = 0; j < side; ++j) {
          prepare(j, stopped, {});
          ++finished;
        }
        // With no tablet left to start, the calling thread goes on asking until the others are done:
        // an interruption does not wait for their tablets.
        if (caller)
          while (finished.load() < side && !stop.Poll()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    // The rest one after the other on all threads, with their progress.
    const std::function<bool()> poll = [&] { return stop.Poll(); };
    for (std::size_t j = side; j < mine.size(); ++j) prepare(j, poll, progress);
    stop.Rethrow(what);
    for (const std::exception_ptr& e : errors)
      if (e) std::rethrow_exception(e);
    return out;
  };
  std::vector<std::string> got;
  try {
    got = farm::Spread(owner, run, "tablet preparations");
  } catch (...) {
    stop.Rethrow(what);  // the farm passes a rank's failure on as its message only
    throw;
  }
  std::vector<std::variant<Tablet, std::string>> tablets;
  for (std::size_t i = 0; i < n; ++i) {
    const nlohmann::json r = FromCbor(got[i]);
    if (r.contains("failure")) {
      tablets.emplace_back(r.at("failure").get<std::string>());
      continue;
    }
    const std::vector<std::uint8_t>& bytes = r.at("checkpoint").get_binary();
    const TabletPlace& place = places[i];
    // Rank 0 files what another rank made in the cache; a rank other than 0 reads from its scratch.
    const TabletPlace here = farm::IsRoot() ? place : PlaceOf(scenario, seeds[i], dir);
    if (!std::filesystem::exists(here.checkpoint)) {
      const std::optional<FileLock> entry = LockEntry(here.dir, {});
      if (!std::filesystem::exists(here.checkpoint)) {  // published whole: a kill never leaves half of it
        PublishFile(here.checkpoint, std::string(bytes.begin(), bytes.end()));
        PublishFile(here.dir + "/tablet.json", here.key.dump(2) + "\n");
      }
    }
    tablets.emplace_back(Tablet{place.checkpoint, ReadProtocolCheckpoint(here.checkpoint)});
  }
  return tablets;
}

}  // namespace

Tablet PrepareTablet(const nlohmann::json& scenario, std::uint64_t seed, const std::string& cache_dir,
                     const ProtocolOptions::Progress& progress) {
  auto t = PrepareSeeds(scenario, {seed}, cache_dir, progress);
  if (auto* why = std::get_if<std::string>(&t[0])) throw ProtocolError(*why);
  return std::move(std::get<Tablet>(t[0]));
}

std::vector<Tablet> PrepareTablets(const nlohmann::json& scenario, std::uint64_t first_seed, std::size_t count,
                                   const std::string& cache_dir,
                                   const std::function<void(std::uint64_t, const std::string&)>& on_skip,
                                   const ProtocolOptions::Progress& progress,
                                   const std::function<bool()>& interrupted) {
  // In rounds: the seeds still missing side by side, then as many further seeds as failed. That takes
  // the same seeds as trying one after the other would: the first `count` that complete.
  std::map<std::uint64_t, Tablet> done;
  std::uint64_t next = first_seed;
  std::string last_failure;
  while (done.size() < count) {
    const std::size_t n = count - done.size();
    if (next - first_seed + n > 2 * count)
      throw ProtocolError("only " + std::to_string(done.size()) + " of " + std::to_string(count) +
                          " tablets prepared from the first " + std::to_string(next - first_seed) +
                          " packing seeds; the last failure: " + last_failure);
    std::vector<std::uint64_t> seeds(n);
    for (std::size_t i = 0; i < n; ++i) seeds[i] = next + i;
    std::vector<std::variant<Tablet, std::string>> round = PrepareSeeds(scenario, seeds, cache_dir, progress, interrupted);
    for (std::size_t i = 0; i < n; ++i) {
      if (auto* t = std::get_if<Tablet>(&round[i])) done.emplace(next + i, std::move(*t));
      else {
        last_failure = std::get<std::string>(round[i]);
        if (on_skip) on_skip(next + i, last_failure);
      }
    }
    next += n;
  }
  std::vector<Tablet> tablets;
  for (auto& [seed, t] : done) tablets.push_back(std::move(t));
  return tablets;
}

std::vector<std::string> CachedTabletEntries(const std::string& cache_dir) {
  std::vector<std::string> entries;
  if (!std::filesystem::is_directory(cache_dir)) return entries;
  for (const auto& e : std::filesystem::directory_iterator(cache_dir))
    // The key is published after the checkpoint: an entry with both is whole.
    if (e.is_directory() && std::filesystem::exists(CheckpointPath(e.path().string(), Stage::kRelaxation)) &&
        std::filesystem::exists(e.path() / "tablet.json"))
      entries.push_back(e.path().filename().string());
  std::sort(entries.begin(), entries.end());
  return entries;
}

CachedTablet ReadCachedTablet(const std::string& cache_dir, const std::string& entry) {
  const std::string dir = cache_dir + "/" + entry;
  const std::vector<std::uint8_t> ckpt = ReadBytes(CheckpointPath(dir, Stage::kRelaxation)), key = ReadBytes(dir + "/tablet.json");
  return {entry, {ckpt.begin(), ckpt.end()}, {key.begin(), key.end()}};
}

void FileTablet(const std::string& cache_dir, const CachedTablet& tablet) {
  if (tablet.entry.empty() || tablet.entry.find('/') != std::string::npos || tablet.entry.rfind("tablet_", 0) != 0)
    throw std::invalid_argument("a cached tablet's entry must be a folder name tablet_<key>; got '" + tablet.entry + "'");
  const std::string dir = cache_dir + "/" + tablet.entry, checkpoint = CheckpointPath(dir, Stage::kRelaxation);
  if (std::filesystem::exists(checkpoint)) return;
  const std::optional<FileLock> entry = LockEntry(dir, {});
  if (std::filesystem::exists(checkpoint)) return;  // filed while this waited for the lock
  PublishFile(checkpoint, tablet.checkpoint);
  PublishFile(dir + "/tablet.json", tablet.key);
}

std::size_t RunsOnePerThread(std::size_t runs) {
  const auto threads = static_cast<std::size_t>(std::max(1, omp_get_max_threads()));
  if (runs < 2) return 0;
  if (runs % threads == 0 || runs >= 2 * threads) return runs;
  return runs / threads * threads;
}

CurveObjective::CurveObjective(nlohmann::json scenario, std::vector<Tablet> tablets, CurveSet data, ParameterSpace space,
                               ObjectiveOptions options)
    : scenario_(std::move(scenario)), tablets_(std::move(tablets)), data_(std::move(data)), space_(std::move(space)),
      options_(std::move(options)) {
  if (tablets_.empty()) throw std::invalid_argument("CurveObjective needs at least one tablet");
  const double peak = *std::max_element(data_.mean.begin(), data_.mean.end());
  for (double sd : data_.sd) weights_.push_back(std::max(sd, options_.floor_fraction * peak));
  nlohmann::json f = {{"scenario", scenario_}, {"grid", data_.grid}, {"mean", data_.mean}, {"w", weights_},
                      {"residuals", "ensemble mean of the tablets"}};
  for (std::size_t k = 0; k < space_.size(); ++k)
    f["space"].push_back({space_[k].name, space_[k].lo, space_[k].hi, space_[k].log});
  for (const Tablet& t : tablets_) f["tablets"].push_back(t.state.scenario);
  fingerprint_ = Fingerprint(f.dump());
  LoadLog();
}

void CurveObjective::LoadLog() {
  if (options_.log_path.empty()) return;
  // Rank 0's file, read there and sent to every rank: the ranks resume from the same evaluations.
  std::string text;
  if (farm::IsRoot() && std::filesystem::exists(options_.log_path)) {
    std::ifstream in(options_.log_path, std::ios::binary);
    // A kill during a write can leave a last line without its newline: end it, so that the next
    // evaluation appended goes on a line of its own instead of being glued to the fragment.
    if (in.seekg(0, std::ios::end); in.tellg() > 0) {
      in.seekg(-1, std::ios::end);
      if (in.get() != '\n') std::ofstream(options_.log_path, std::ios::app) << '\n';
    }
    in.seekg(0);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  text = farm::Broadcast(text);
  std::istringstream in(text);
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception&) {
      continue;  // a line cut short by an interruption
    }
    if (!j.is_object() || !j.contains("fingerprint") || j.at("fingerprint") != fingerprint_) continue;  // another fit's
    if (std::optional<Evaluation> e = FromLogLine(j, options_.log_path + ":" + std::to_string(number)))
      cache_[e->values] = std::move(*e);
  }
}

// An evaluation of this fit from its log line, or none (the point is evaluated again) when the line
// does not hold one this objective could have written: fields of the wrong type or count, a
// non-finite cost or residual (JSON null) of an evaluation marked ok. The reason goes to
// options_.on_log_line_skipped.
std::optional<Evaluation> CurveObjective::FromLogLine(const nlohmann::json& j, const std::string& where) const {
  Evaluation e;
  std::string why;
  try {
    e.values = j.at("values").get<std::vector<double>>();
    e.ok = j.at("ok").get<bool>();
    e.failure = j.value("failure", "");
    e.seconds = j.at("seconds").get<double>();
    if (e.values.size() != space_.size())
      why = std::to_string(e.values.size()) + " parameter values; expected " + std::to_string(space_.size());
    else if (e.ok) {
      e.residuals = j.at("residuals").get<std::vector<double>>();
      e.simulated = j.at("simulated").get<std::vector<double>>();
      e.cost = j.at("cost").get<double>();
      if (e.residuals.size() != residual_count() || e.simulated.size() != residual_count() * tablets_.size())
        why = std::to_string(e.residuals.size()) + " residuals and " + std::to_string(e.simulated.size()) +
              " simulated points; expected " + std::to_string(residual_count()) + " and " +
              std::to_string(residual_count() * tablets_.size());
    }
  } catch (const nlohmann::json::exception& ex) {
    // nlohmann writes a non-finite number as null: an evaluation of a build that kept non-finite costs.
    why = std::string("a field is missing or of the wrong type (a non-finite cost or residual is written as null): ") + ex.what();
  }
  if (why.empty() && e.ok && !std::isfinite(e.cost)) why = "a non-finite cost";
  if (!why.empty()) {
    if (options_.on_log_line_skipped) options_.on_log_line_skipped(where + ": skipped, evaluated again: " + why);
    return std::nullopt;
  }
  e.from_log = true;
  return e;
}

void CurveObjective::AppendLog(const Evaluation& e) const {
  if (options_.log_path.empty() || !farm::IsRoot()) return;
  nlohmann::json j = {{"fingerprint", fingerprint_}, {"values", e.values}, {"parameters", space_.Describe(e.values)},
                      {"ok", e.ok}, {"failure", e.failure}, {"cost", e.cost}, {"seconds", e.seconds},
                      {"residuals", e.residuals}, {"simulated", e.simulated}};
  std::ofstream out(options_.log_path, std::ios::app);
  out << j.dump() << '\n';  // one line per evaluation: a kill leaves at most one partial line
}

std::vector<double> CurveObjective::SimulateOnGrid(const std::vector<double>& values, std::size_t tablet) const {
  const ProtocolResult r = Simulate(values, tablet, data_.grid.back() + options_.window_margin);
  const calibration::Curve c = FromCurveRows(r.diametral.curve, "simulated").curve;
  if (c.dLD.empty()) throw ProtocolError("the simulated curve is empty");
  std::vector<double> out;
  for (double x : data_.grid) out.push_back(Interpolate(c.dLD, c.sigma1, x));
  return out;
}

ProtocolResult CurveObjective::Simulate(const std::vector<double>& values, std::size_t tablet, double max_dLD) const {
  // The fit's scenario at these values; the tablet keeps its own settings for stages 1-4.
  nlohmann::json j = scenario_;
  space_.Apply(values, j);
  ApplyOverride(j, "diametral.max_dLD=" + nlohmann::json(max_dLD).dump());
  ApplyOverride(j, "diametral.stop_fraction_of_peak=0");  // cover the whole window
  return RunBondedStage(tablets_[tablet].state, j);
}

// A residual that is not finite (a zero weight: data whose stress is zero everywhere; a simulation
// that diverged) gives no cost to compare and no slope: the point is infeasible, and says why.
void CurveObjective::CheckFinite(const Evaluation& e, const std::vector<double>& mean) const {
  if (std::isfinite(e.cost)) return;
  for (std::size_t k = 0; k < e.residuals.size(); ++k) {
    if (std::isfinite(e.residuals[k])) continue;
    std::ostringstream s;
    s << "non-finite residual " << e.residuals[k] << " at dL/D = " << data_.grid[k] << " (simulated " << mean[k]
      << " Pa, data " << data_.mean[k] << " Pa, weight " << weights_[k] << " Pa)";
    if (!(weights_[k] > 0.0)) s << ": the weight is zero because the data's peak stress is " << *std::max_element(data_.mean.begin(), data_.mean.end()) << " Pa";
    throw ProtocolError(s.str());
  }
  throw ProtocolError("non-finite cost " + std::to_string(e.cost) + " (the squared residuals overflow)");
}

std::vector<const Evaluation*> Objective::EvaluateMany(const std::vector<std::vector<double>>& points) {
  std::vector<const Evaluation*> out;
  for (const std::vector<double>& p : points) out.push_back(&Evaluate(p));
  return out;
}

const Evaluation& CurveObjective::Evaluate(const std::vector<double>& values) { return *EvaluateMany({values})[0]; }

std::vector<const Evaluation*> CurveObjective::EvaluateMany(const std::vector<std::vector<double>>& points) {
  std::vector<std::vector<double>> fresh;  // the points not evaluated yet, each once, in order
  for (const std::vector<double>& p : points)
    if (!cache_.count(p) && std::find(fresh.begin(), fresh.end(), p) == fresh.end()) fresh.push_back(p);
  if (!fresh.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t T = tablets_.size(), runs = fresh.size() * T;
    // Run i: tablet i mod T at point i / T. Its curve on the grid, or why it failed.
    const farm::Runner run = [&](const std::vector<std::size_t>& mine) {
      std::vector<std::string> out(mine.size());
      const auto one = [&](std::size_t j) {
        try {
          out[j] = Cbor({{"grid", SimulateOnGrid(fresh[mine[j] / T], mine[j] % T)}});
        } catch (const std::exception& ex) {
          out[j] = Cbor({{"failure", ex.what()}});
        }
      };
      const std::size_t side = RunsOnePerThread(mine.size());
#pragma omp parallel for schedule(dynamic, 1) if (side > 1)
      for (std::size_t j = 0; j < side; ++j) one(j);
      for (std::size_t j = side; j < mine.size(); ++j) one(j);  // on all threads
      return out;
    };
    const std::vector<int> owner = farm::RoundRobin(runs);
    const std::vector<std::string> got = farm::Spread(owner, run, "tablet runs of an evaluation");
    simulations_ += runs;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (std::size_t p = 0; p < fresh.size(); ++p) {
      std::vector<std::vector<double>> on_grid(T);
      std::vector<std::string> failures(T);
      std::vector<int> ranks(T);
      for (std::size_t t = 0; t < T; ++t) {
        const nlohmann::json r = FromCbor(got[p * T + t]);
        if (r.contains("failure")) failures[t] = r.at("failure").get<std::string>();
        else on_grid[t] = r.at("grid").get<std::vector<double>>();
        ranks[t] = farm::WorldRankOf(owner[p * T + t]);  // the job's rank, under a farm::Local too
      }
      Evaluation e = Assemble(fresh[p], std::move(on_grid), failures, ranks);
      e.seconds = seconds;
      AppendLog(e);
      const Evaluation& stored = cache_[fresh[p]] = std::move(e);
      if (options_.on_evaluation) options_.on_evaluation(stored, cache_.size());
    }
  }
  std::vector<const Evaluation*> out;
  for (const std::vector<double>& p : points) {
    out.push_back(&cache_.at(p));
    asked_.insert(p);
  }
  return out;
}

Evaluation CurveObjective::Assemble(const std::vector<double>& values, std::vector<std::vector<double>> on_grid,
                                    const std::vector<std::string>& failures, const std::vector<int>& ranks) const {
  Evaluation e;
  e.values = values;
  try {
    for (std::size_t t = 0; t < failures.size(); ++t) {
      if (failures[t].empty()) continue;
      // The tablet and its packing seed in the log; the rank (which depends on the rank count) only
      // in the report.
      e.failed_rank = ranks[t];
      const nlohmann::json& sample = tablets_[t].state.scenario.contains("sample") ? tablets_[t].state.scenario.at("sample")
                                                                                    : nlohmann::json::object();
      throw ProtocolError("tablet " + std::to_string(t + 1) + " of " + std::to_string(failures.size()) +
                          (sample.contains("seed") ? " (packing seed " + sample.at("seed").dump() + ")" : std::string()) +
                          ": " + failures[t]);
    }
    for (const std::vector<double>& c : on_grid) e.simulated.insert(e.simulated.end(), c.begin(), c.end());
    const std::vector<double> mean = SimulatedMean(e);
    for (std::size_t k = 0; k < data_.grid.size(); ++k) e.residuals.push_back((mean[k] - data_.mean[k]) / weights_[k]);
    for (double r : e.residuals) e.cost += r * r;
    CheckFinite(e, mean);
    e.ok = true;
  } catch (const std::exception& ex) {
    e.ok = false;
    e.failure = ex.what();
    e.residuals.clear();
    e.simulated.clear();
  }
  return e;
}

std::vector<double> CurveObjective::SimulatedMean(const Evaluation& e) const {
  const std::size_t m = data_.grid.size();
  std::vector<double> mean(m, 0.0);
  for (std::size_t i = 0; i < e.simulated.size(); ++i) mean[i % m] += e.simulated[i] / static_cast<double>(tablets_.size());
  return mean;
}

std::optional<Eigen::MatrixXd> CurveObjective::PackingScatter(const Evaluation& e) const {
  const auto m = static_cast<Eigen::Index>(data_.grid.size());
  const std::size_t R = data_.on_grid.size(), T = tablets_.size();
  if (R + T < 3 || e.simulated.size() != T * data_.grid.size()) return std::nullopt;
  auto curves = [&](std::size_t side, std::size_t c) {
    return side == 0 ? Eigen::Map<const Eigen::VectorXd>(data_.on_grid[c].data(), m)
                     : Eigen::Map<const Eigen::VectorXd>(e.simulated.data() + c * static_cast<std::size_t>(m), m);
  };
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(m, m);
  for (std::size_t side = 0; side < 2; ++side) {
    const std::size_t n = side == 0 ? R : T;
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(m);
    for (std::size_t c = 0; c < n; ++c) mean += curves(side, c) / static_cast<double>(n);
    for (std::size_t c = 0; c < n; ++c) {
      const Eigen::VectorXd dev = curves(side, c) - mean;
      C += dev * dev.transpose();
    }
  }
  C /= static_cast<double>(R + T - 2);
  const Eigen::VectorXd w_inv = Eigen::Map<const Eigen::VectorXd>(weights_.data(), m).cwiseInverse();
  return w_inv.asDiagonal() * C * w_inv.asDiagonal() * (1.0 / static_cast<double>(R) + 1.0 / static_cast<double>(T));
}

std::vector<bool> CurveObjective::AfterPeak() const {
  const auto peak = static_cast<std::size_t>(std::max_element(data_.mean.begin(), data_.mean.end()) - data_.mean.begin());
  std::vector<bool> after(data_.grid.size());
  for (std::size_t k = 0; k < after.size(); ++k) after[k] = k > peak;
  return after;
}

std::vector<std::vector<double>> CurveObjective::CachedValues() const {
  std::vector<std::vector<double>> v;
  for (const auto& [values, e] : cache_) v.push_back(values);
  return v;
}

std::vector<CurveRow> CurveObjective::Curve(const std::vector<double>& values) {
  ++simulations_;
  return Simulate(values, 0, data_.grid.back() + options_.window_margin).diametral.curve;
}

}  // namespace agglofit::calibration
