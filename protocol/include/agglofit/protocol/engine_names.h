#pragma once
// The engine's vocabulary that the protocol speaks: the tablet experiment is built from the
// engine's state, model and simulation, and names them without the engine:: prefix.
#include "agglofit/engine/model_config.h"
#include "agglofit/engine/simulation.h"
#include "agglofit/engine/state.h"
#include "agglofit/engine/vtk_writer.h"

namespace agglofit::protocol {

using engine::BondFormation;
using engine::Bonds;
using engine::ConfigError;
using engine::EngineConfig;
using engine::kPi;
using engine::Model;
using engine::Particles;
using engine::Simulation;
using engine::Snapshot;
using engine::State;
using engine::Vec3;

}  // namespace agglofit::protocol
