#include "agglofit/calibration/objective.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "agglofit/engine/observables.h"

namespace agglofit::calibration {

using namespace agglofit::engine;

namespace {

std::string Hex(std::uint64_t h) {
  std::ostringstream s;
  s << std::hex << h;
  return s.str();
}

std::string Fingerprint(const std::string& text) { return Hex(Fnv1a(text.data(), text.size())); }

}  // namespace

Tablet PrepareTablet(const nlohmann::json& scenario, std::uint64_t seed, const std::string& cache_dir,
                     const ProtocolOptions::Progress& progress) {
  nlohmann::json j = scenario;
  ApplyOverride(j, "sample.seed=" + std::to_string(seed));
  Scenario sc = ParseScenario(j);
  // The key: what the first four stages read (CheckResumable's rule), not the bonds or the platens.
  nlohmann::json key = sc.resolved;
  key["engine"].erase("bond");
  key.erase("diametral");
  // Bumped when the protocol's stages 1-4 change behaviour, so older cached tablets are not reused.
  key["tablet_protocol_revision"] = 2;
  const std::string dir = cache_dir + "/tablet_" + Fingerprint(key.dump());
  const std::string ckpt = CheckpointPath(dir, Stage::kRelaxation);
  if (!std::filesystem::exists(ckpt)) {
    ProtocolOptions opt;
    opt.checkpoint_dir = dir;
    opt.last_stage = Stage::kRelaxation;
    opt.progress = progress;
    RunProtocol(sc, opt);
    std::ofstream(dir + "/tablet.json") << key.dump(2) << '\n';
  }
  return {ckpt, ReadProtocolCheckpoint(ckpt)};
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
  if (options_.log_path.empty() || !std::filesystem::exists(options_.log_path)) return;
  std::ifstream in(options_.log_path, std::ios::binary);
  // A kill during a write can leave a last line without its newline: end it, so that the next
  // evaluation appended goes on a line of its own instead of being glued to the fragment.
  if (in.seekg(0, std::ios::end); in.tellg() > 0) {
    in.seekg(-1, std::ios::end);
    if (in.get() != '\n') std::ofstream(options_.log_path, std::ios::app) << '\n';
  }
  in.seekg(0);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception&) {
      continue;  // a line cut short by an interruption
    }
    if (j.value("fingerprint", "") != fingerprint_) continue;  // another fit's evaluation
    Evaluation e;
    e.values = j.at("values").get<std::vector<double>>();
    e.ok = j.at("ok").get<bool>();
    e.failure = j.value("failure", "");
    e.residuals = j.at("residuals").get<std::vector<double>>();
    e.simulated = j.at("simulated").get<std::vector<double>>();
    e.cost = j.at("cost").get<double>();
    e.seconds = j.at("seconds").get<double>();
    e.from_log = true;
    cache_[e.values] = e;
  }
}

void CurveObjective::AppendLog(const Evaluation& e) const {
  if (options_.log_path.empty()) return;
  nlohmann::json j = {{"fingerprint", fingerprint_}, {"values", e.values}, {"parameters", space_.Describe(e.values)},
                      {"ok", e.ok}, {"failure", e.failure}, {"cost", e.cost}, {"seconds", e.seconds},
                      {"residuals", e.residuals}, {"simulated", e.simulated}};
  std::ofstream out(options_.log_path, std::ios::app);
  out << j.dump() << '\n';  // one line per evaluation: a kill leaves at most one partial line
}

ProtocolResult CurveObjective::Simulate(const std::vector<double>& values, std::size_t tablet, double max_dLD) {
  // The tablet's own settings for stages 1-4; the bonds and the platens from the fit's scenario.
  nlohmann::json j = tablets_[tablet].state.scenario;
  if (scenario_.contains("engine") && scenario_["engine"].contains("bond")) j["engine"]["bond"] = scenario_["engine"]["bond"];
  if (scenario_.contains("diametral")) j["diametral"] = scenario_["diametral"];
  space_.Apply(values, j);
  ApplyOverride(j, "diametral.max_dLD=" + nlohmann::json(max_dLD).dump());
  ApplyOverride(j, "diametral.stop_fraction_of_peak=0");  // cover the whole window
  ++simulations_;
  return RunProtocol(ParseScenario(j), ProtocolOptions{}, tablets_[tablet].state);
}

const Evaluation& CurveObjective::Evaluate(const std::vector<double>& values) {
  if (const auto it = cache_.find(values); it != cache_.end()) return it->second;
  Evaluation e;
  e.values = values;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    for (std::size_t t = 0; t < tablets_.size(); ++t) {
      const ProtocolResult r = Simulate(values, t, data_.grid.back() + options_.window_margin);
      std::vector<double> xs, ys;
      for (const CurveRow& row : r.diametral.curve) {
        xs.push_back(row.dLD);
        ys.push_back(row.sigma1);
      }
      if (xs.empty()) throw ProtocolError("the simulated curve is empty");
      for (double x : data_.grid) e.simulated.push_back(Interpolate(xs, ys, x));
    }
    const std::vector<double> mean = SimulatedMean(e);
    for (std::size_t k = 0; k < data_.grid.size(); ++k) e.residuals.push_back((mean[k] - data_.mean[k]) / weights_[k]);
    e.ok = true;
    for (double r : e.residuals) e.cost += r * r;
  } catch (const std::exception& ex) {
    e.ok = false;
    e.failure = ex.what();
    e.residuals.clear();
    e.simulated.clear();
  }
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  AppendLog(e);
  const Evaluation& stored = cache_[values] = e;
  if (options_.on_evaluation) options_.on_evaluation(stored, cache_.size());
  return stored;
}

std::vector<double> CurveObjective::SimulatedMean(const Evaluation& e) const {
  const std::size_t m = data_.grid.size();
  std::vector<double> mean(m, 0.0);
  for (std::size_t i = 0; i < e.simulated.size(); ++i) mean[i % m] += e.simulated[i] / static_cast<double>(tablets_.size());
  return mean;
}

std::vector<CurveRow> CurveObjective::Curve(const std::vector<double>& values) {
  return Simulate(values, 0, data_.grid.back() + options_.window_margin).diametral.curve;
}

}  // namespace agglofit::calibration
