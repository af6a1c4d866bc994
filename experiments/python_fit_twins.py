#!/usr/bin/python3
"""Fits E_b and sigma_c to the shipped twins of plain potato starch (data/twins/ps_153MPa: made by
agglofit at E_b = 220, sigma_c = 12 MPa on packings 101-103) from Python, as `agglofit fit` would:
the default scenario (5,000 particles, 153 MPa), Ceres, three tablets of packing seeds 1-3.

    PYTHONPATH=build/python /usr/bin/python3 experiments/python_fit_twins.py [--max-evaluations N]
        [--set path=value ...] [--cache DIR] [--out DIR]

It takes about as long as the main job's fit (README, Quick start: ~40 min, plus ~7 min to prepare the
three tablets on an empty cache). Ctrl-C stops it at the next progress report; a rerun with the same
--out resumes from its evaluation log.
"""
import argparse
import json
import pathlib
import sys
import time

import agglofit

ROOT = pathlib.Path(__file__).resolve().parents[1]
START = time.monotonic()


def report(event):
    t = time.monotonic() - START
    kind = event["event"]
    if kind == "stage":
        print(f"\r[{t:7.0f} s] {event['stage']:<11} step {event['steps']:>9}  {event['quantity']}", end="",
              file=sys.stderr, flush=True)
    elif kind == "evaluation":
        values = ", ".join(f"{k} {v:.4g}" for k, v in event["values"].items())
        state = f"cost {event['cost']:.4g}" if event["ok"] else f"infeasible: {event['failure']}"
        print(f"\r[{t:7.0f} s] evaluation {event['count']}: {values}: {state} ({event['seconds']:.0f} s)",
              file=sys.stderr, flush=True)
    elif kind in ("message", "warning"):
        print(f"\r[{t:7.0f} s] {kind}: {event['message']}", file=sys.stderr, flush=True)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--max-evaluations", type=int, default=20, help="Ceres's budget of DEM evaluations")
    p.add_argument("--set", action="append", default=[], help="scenario override path=value (repeatable)")
    p.add_argument("--cache", default="out/tablets", help="folder of prepared tablets")
    p.add_argument("--out", default="out/python_fit_twins", help="output folder (fit.json, evaluations.jsonl)")
    a = p.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    curves = sorted((ROOT / "data/twins/ps_153MPa").glob("replicate_*.csv"))
    r = agglofit.fit(curves, None, set=a.set, method="ceres", max_evaluations=a.max_evaluations, cache=a.cache,
                     log_path=out / "evaluations.jsonl", progress=report)
    grid = r.pop("grid")
    (out / "fit.json").write_text(json.dumps(r, indent=2) + "\n")
    for q in r["parameters"]:
        sigma = "-" if q["sigma"] is None else f"{q['sigma']:.3g}"
        print(f"{q['name']} = {q['value']:.4g} +- {sigma} {q['unit']}")
    print(f"weighted RMS residual {r['residual_rms']:.3f} over {len(grid['dLD'])} grid points; "
          f"{r['evaluations']} evaluations in {r['wall_seconds']:.0f} s ({r['termination']})")
    print(f"the twins were made at E_b = 220 MPa, sigma_c = 12 MPa; outputs in {out}")


if __name__ == "__main__":
    main()
