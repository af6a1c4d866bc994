# Shared inputs of the Python tests (tests/CMakeLists.txt runs them through ctest with the build
# tree's module on PYTHONPATH): a tiny scenario and one protocol run of it, made once per session.
import os
import pathlib

import pytest

import agglofit

SOURCE_DIR = pathlib.Path(os.environ.get("AGGLOFIT_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


def tiny_scenario():
    """300 particles at 38 MPa with fast walls (the C++ tests' protocol_run): the whole protocol in a
    few seconds."""
    return {"sample": {"particles": 300, "seed": 7},
            "compaction": {"sigma_z_Pa": 38e6, "piston_speed_m_s": 4e-3, "record_every_steps": 200},
            "relaxation": {"kinetic_energy_ratio": 0.05, "min_steps": 500},
            "diametral": {"platen_speed_m_s": 4e-3, "max_dLD": 0.06, "output_every_dLD": 2e-4,
                          "seating_max_travel_over_D": 0.3}}


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE_DIR


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """The tiny scenario's protocol with its checkpoints, and every progress report it made."""
    checkpoints = tmp_path_factory.mktemp("tiny_run")
    events = []
    result = agglofit.run_scenario(tiny_scenario(), checkpoint_dir=checkpoints, progress=events.append,
                                   progress_seconds=0.0)
    return {"result": result, "events": events, "checkpoints": checkpoints}
