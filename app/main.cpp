// agglofit: fit bonded-particle DEM models to diametral compression tests of agglomerates.
#include <CLI/CLI.hpp>
#include <omp.h>

#include <exception>
#include <iostream>

#include "agglofit/calibration/farm.h"
#include "commands.h"
#include "wait_policy.h"
#include "version.h"

namespace agglofit::app {

void AddThreadsOption(CLI::App* cmd) {
  cmd->add_option_function<int>("--threads", [](int n) { omp_set_num_threads(n); },
                                "OpenMP threads (default: all cores; fewer while that is faster)")
      ->check(CLI::Range(1, 1024));
}

}  // namespace agglofit::app

int main(int argc, char** argv) {
  agglofit::app::RestartWithWaitPolicy(argv);  // before anything else runs (wait_policy.h)
  // Under mpirun: one rank of the evaluation farm (calibration/farm.h); otherwise the only one.
  agglofit::calibration::farm::Session farm(argc, argv);
  CLI::App app{"agglofit: bonded-particle DEM of tablets (Horabik et al. 2020) and its calibration"};
  app.set_version_flag("--version", std::string("agglofit ") + agglofit::app::kVersion + " (git " +
                                         agglofit::app::kGitRevision + ")");
  app.require_subcommand(1);
  agglofit::app::RegisterBench(app);
  agglofit::app::RegisterSimulate(app);
  agglofit::app::RegisterSynth(app);
  agglofit::app::RegisterFit(app);
  agglofit::app::RegisterCharacterise(app);
  agglofit::app::RegisterTable(app);
  agglofit::app::RegisterClassify(app);
  agglofit::app::RegisterTrainRule(app);
  agglofit::app::RegisterGap(app);
  agglofit::app::RegisterGapCheck(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    agglofit::calibration::farm::Fail(e.what());
    return 1;
  }
  return 0;
}
