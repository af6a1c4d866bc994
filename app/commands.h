#pragma once
// Sub-commands of the agglofit command line; each registers its options and its callback.
#include <CLI/CLI.hpp>

namespace agglofit::app {

void RegisterBench(CLI::App& app);
void RegisterSimulate(CLI::App& app);
void RegisterSynth(CLI::App& app);
void RegisterFit(CLI::App& app);
void RegisterCharacterise(CLI::App& app);
void RegisterTable(CLI::App& app);
void RegisterClassify(CLI::App& app);
void RegisterTrainRule(CLI::App& app);
void RegisterGap(CLI::App& app);
void RegisterGapCheck(CLI::App& app);

// --threads N for a command that simulates: the OpenMP threads (default: all cores). Either way the
// engine drops to fewer threads while that runs faster (a busy machine: engine/thread_governor.h).
void AddThreadsOption(CLI::App* cmd);

}  // namespace agglofit::app
