#!/usr/bin/env python3
"""The table of experiments/mode_effects.sh: per effect setting and variant, sigma_f over the packings
(from the curves' peaks), the set's mode under the shipped rule with P(brittle | failed), and the mean
steepest drop and 90-60 % fall rate (calibration/breakage_mode.h).

Usage: mode_effects.py OUT
"""
import csv
import json
import os
import statistics as st
import sys

PAPER = {"PS": "semi-brittle", "PS_steamed": "semi-brittle", "sugar_or_gluten": "semi-brittle",
         "sugar_steamed": "brittle", "semi_exemplar": "semi-brittle"}


def peak(path):
    rows = [r for r in csv.reader(line for line in open(path) if not line.startswith("#"))]
    col = rows[0].index("sigma1_MPa")
    return max(float(r[col]) for r in rows[1:])


def main(out):
    print(f"{'setting':20s} {'variant':16s} {'sigma_f [MPa]':>15s} {'mode':13s} {'P(b|f)':>6s} {'drop':>5s} {'fall':>5s}  paper")
    for setting in sorted(os.listdir(out)):
        for label in PAPER:
            d = f"{out}/{setting}/{label}"
            if not os.path.exists(f"{d}/classification.json"):
                continue
            j = json.load(open(f"{d}/classification.json"))
            peaks = [peak(f"{d}/replicate_{k}.csv") for k in (1, 2, 3) if os.path.exists(f"{d}/replicate_{k}.csv")]
            p = j["combined"]["probability"]
            pbf = p["brittle"] / max(1e-12, 1 - p["ductile"])
            feats = [c["features"] for c in j["curves"]]
            drop = st.mean(f["steepest_drop"] for f in feats)
            falls = [f["fall_rate"] for f in feats if f.get("fall_rate") is not None]
            fall = f"{st.mean(falls):5.2f}" if falls else "    -"
            sf = f"{st.mean(peaks):.3f} +- {st.stdev(peaks):.3f}" if len(peaks) > 1 else f"{peaks[0]:.3f}"
            print(f"{setting:20s} {label:16s} {sf:>15s} {j['combined']['mode']:13s} {pbf:6.2f} {drop:5.2f} {fall}  {PAPER[label]}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
