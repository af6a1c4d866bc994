"""agglofit: bonded-particle DEM of tablets (Horabik et al. 2020) and its calibration, from Python.

The verbs of the command line as library calls:

    run_scenario   the five-stage protocol on a scenario (a dict, a JSON file or None: the default)
    synthesise     synthetic twin curves at known bond parameters (simulations, not measurements)
    fit            bond parameters fitted to sigma_1(dL/D) curves (files or arrays), NLopt or Ceres
    classify       the breakage mode of curves (files or arrays)
    characterise   fit, classify, and the place on the paper's mode map
    gap            where the fitted model misses the curves and which effect causes it

Curves come back as dicts of NumPy arrays named like the CSV columns (dLD, sigma1_MPa, ...). Bad
input raises agglofit.Error (or one of its subclasses: ConfigError, CurveError, ProtocolError,
CheckpointError, TimeStepError, DataFileError) with the command line's message, naming the file,
line or JSON path. `progress`, where accepted, is called with a dict per report ("event": "stage",
"stage_end", "evaluation", "twin", "message" or "warning"); Ctrl-C, or an exception the callback
raises, stops the run at the next report.
"""

import contextlib
import os
import tempfile

import numpy as np

# How the OpenMP threads wait between parallel regions, set before the native module loads libgomp
# (the command line's app/wait_policy.h says why).
if "OMP_WAIT_POLICY" not in os.environ:
    os.environ.setdefault("GOMP_SPINCOUNT", "10000")

from ._core import (CheckpointError, ConfigError, CurveError, DataFileError, Error, ProtocolError,
                    TimeStepError)
from . import _core

__all__ = ["run_scenario", "synthesise", "fit", "classify", "characterise", "gap", "Error", "ConfigError",
           "CurveError", "ProtocolError", "CheckpointError", "TimeStepError", "DataFileError"]


def run_scenario(scenario=None, *, set=(), from_checkpoint="", checkpoint_dir="", last_stage="diametral",
                 progress=None, progress_seconds=0.5):
    """Runs the protocol (simulate): every stage up to `last_stage`, or those after `from_checkpoint`.

    scenario: a dict (protocol/scenario.h), a JSON file, or None for the default scenario; `set`:
    "path=value" overrides. Returns summary.json's values with the arrays "curve" (curve.csv's
    columns), "compaction" and "profile", and the protocol "record".
    """
    return _core.run_scenario(_scenario(scenario), list(set), os.fspath(from_checkpoint),
                              os.fspath(checkpoint_dir), last_stage, progress_seconds, progress)


def synthesise(E_b_MPa, sigma_c_MPa, scenario=None, *, set=(), replicates=3, first_seed=1, cache="out/tablets",
               progress=None):
    """Twin curves at E_b and sigma_c = tau_c (synth): one run_scenario-like dict per packing seed."""
    return _core.synthesise(E_b_MPa, sigma_c_MPa, _scenario(scenario), list(set), replicates, first_seed,
                            os.fspath(cache), progress)


def classify(curves, *, radius_m=0.0, thickness_m=0.0, rule=None):
    """Breakage modes (classify) of curve files or arrays (a dict with dLD and sigma1_MPa, e.g.
    run_scenario(...)["curve"]). Returns {"curves": [one per curve], "combined": the material's call
    (with several curves)}; each with "mode" and "probability" (brittle, semi_brittle, ductile).
    `rule`: a rule file (agglofit train-rule) or a dict of its fields; None: the shipped rule."""
    return _core.classify(_curve_list(curves), radius_m, thickness_m, _rule(rule))


def fit(curves, scenario=None, *, set=(), method="ceres", parameters=("E_b", "sigma_c"), max_evaluations=20,
        global_evaluations=5, tablets=0, tablet_seeds=(), grid_points=60, radius_m=0.0, thickness_m=0.0,
        cache="out/tablets", log_path="", full_curve=False, progress=None):
    """Fits `parameters` to the curves (fit): files, or arrays (dicts with dLD and sigma1_MPa, or
    (dLD, sigma1_MPa) pairs). Returns fit.json's values and "grid" (fit_curve.csv's columns)."""
    with _curve_files(curves) as files:
        args = _fit_args(files, scenario, set, method, parameters, max_evaluations, global_evaluations, tablets,
                         tablet_seeds, grid_points, radius_m, thickness_m, cache, log_path, full_curve)
        return _core.fit(args, progress)


def characterise(curves, scenario=None, *, name="material", facts="data/paper_facts.json", set=(), method="ceres",
                 parameters=("E_b", "sigma_c"), max_evaluations=20, global_evaluations=5, tablets=0,
                 tablet_seeds=(), grid_points=60, radius_m=0.0, thickness_m=0.0, cache="out/tablets", log_path="",
                 rule=None, progress=None):
    """Fit, breakage modes of the data and of the fitted curve, and the mode map (characterise).
    `rule` as for classify."""
    with _curve_files(curves) as files:
        args = _fit_args(files, scenario, set, method, parameters, max_evaluations, global_evaluations, tablets,
                         tablet_seeds, grid_points, radius_m, thickness_m, cache, log_path, True)
        return _core.characterise(args, name, os.fspath(facts), _rule(rule), progress)


def gap(curves, scenario=None, *, set=(), conditions="", effects=(), held_out="", tablet_seeds=(), grid_points=40,
        base_evaluations=14, refit_candidates=2, refit_evaluations=12, cache="out/tablets", log_path="",
        progress=None):
    """The gap diagnosis (gap) on curve files: returns gap.json as a dict."""
    o = _core.GapOptions()
    o.effects, o.held_out, o.tablet_seeds = list(effects), held_out, list(tablet_seeds)
    o.grid_points, o.base_evaluations = grid_points, base_evaluations
    o.refit_candidates, o.refit_evaluations = refit_candidates, refit_evaluations
    o.cache, o.log_path = os.fspath(cache), os.fspath(log_path)
    return _core.gap([os.fspath(c) for c in _curve_list(curves)], _scenario(scenario), list(set),
                     os.fspath(conditions), o, progress)


def _rule(rule):
    return rule if rule is None or isinstance(rule, dict) else os.fspath(rule)


def _scenario(scenario):
    return os.fspath(scenario) if isinstance(scenario, os.PathLike) else scenario


def _curve_list(curves):
    """One curve (a path or a dict of arrays) or a list of them."""
    if isinstance(curves, (str, os.PathLike, dict)):
        return [curves]
    return list(curves)


def _fit_args(files, scenario, set, method, parameters, max_evaluations, global_evaluations, tablets, tablet_seeds,
              grid_points, radius_m, thickness_m, cache, log_path, full_curve):
    a = _core.FitArgs()
    a.curves, a.scenario, a.set = files, _scenario(scenario), list(set)
    a.method, a.parameters = method, list(parameters)
    a.max_evaluations, a.global_evaluations = max_evaluations, global_evaluations
    a.tablets, a.tablet_seeds, a.grid_points = tablets, list(tablet_seeds), grid_points
    a.radius_m, a.thickness_m = radius_m, thickness_m
    a.cache, a.log_path, a.full_curve = os.fspath(cache), os.fspath(log_path), full_curve
    return a


@contextlib.contextmanager
def _curve_files(curves):
    """The curves as CSV files the library reads (and checks): paths as given, arrays written to
    curve_<k>.csv (dLD, sigma1_MPa) in a temporary folder, so their errors name curve_<k>.csv."""
    items = [curves] if isinstance(curves, (str, os.PathLike, dict)) else list(curves)
    with tempfile.TemporaryDirectory(prefix="agglofit_curves_") as tmp:
        files = []
        for k, c in enumerate(items):
            if isinstance(c, (str, os.PathLike)):
                files.append(os.fspath(c))
                continue
            dld, sigma = (c["dLD"], c["sigma1_MPa"]) if isinstance(c, dict) else c
            dld, sigma = np.asarray(dld, dtype=float), np.asarray(sigma, dtype=float)
            if dld.shape != sigma.shape or dld.ndim != 1:
                raise CurveError(f"curves[{k}]: dLD has shape {dld.shape}, sigma1_MPa {sigma.shape}; "
                                 "expected two 1-D arrays of one length")
            path = os.path.join(tmp, f"curve_{k}.csv")
            np.savetxt(path, np.column_stack([dld, sigma]), delimiter=",", header="dLD,sigma1_MPa", comments="",
                       fmt="%.17g")
            files.append(path)
        yield files
