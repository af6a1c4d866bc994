#!/usr/bin/env python3
"""How well do the breakage-mode features separate the paper's brittle and semi-brittle exemplars?

Reads `classification.json` (written by `agglofit classify --json`) of the two Fig. 11 exemplar sets
(brittle E_b 400 / sigma_c 18, semi-brittle 200 / 7.5 MPa) on training packings, and prints per
feature the class means, ranges and d' = (mean_brittle - mean_semi) / pooled sd. Then it re-centres
the brittleness terms of the rule on those packings (threshold: the midpoint of the class means;
scale: the pooled sd; each term clamped to +-2 and averaged as calibration/breakage_mode.h does) and
gives, for every further folder named, the set's P(brittle | failed) under the rule as shipped (from
the JSON), the re-centred rule with the four features of the shipped rule, and roundness alone.

Usage: mode_separation.py TRAIN_BRITTLE_DIR TRAIN_SEMI_DIR [LABEL=DIR ...]
"""
import json
import math
import statistics as st
import sys

FEATURES = {"steepest_drop": +1, "fall_rate": +1, "peak_roundness": -1, "kinetic_energy_jump": +1}
REPORTED = ["secant_to_tangent", "break_rate_sharpness", "drop_after_peak", "plateau_length"]


def curves(folder):
    return json.load(open(f"{folder}/classification.json"))["curves"]


def rule(train, names):
    out = {}
    for f in names:
        a = [c["features"][f] for c in train["brittle"] if c["features"].get(f) is not None]
        b = [c["features"][f] for c in train["semi"] if c["features"].get(f) is not None]
        out[f] = ((st.mean(a) + st.mean(b)) / 2, math.sqrt((st.variance(a) + st.variance(b)) / 2))
    return out


def p_brittle(features, r):
    terms = [max(-2.0, min(2.0, FEATURES[f] * (features[f] - t) / s)) for f, (t, s) in r.items()
             if features.get(f) is not None]
    m = sum(terms) / len(terms)
    return 1.0 / (1.0 + math.exp(-2.0 * m))  # the rule's gain, 2


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    train = {"brittle": curves(argv[1]), "semi": curves(argv[2])}
    print(f"training packings: {len(train['brittle'])} brittle, {len(train['semi'])} semi-brittle")
    print(f"{'feature':22s} {'brittle mean [range]':>24s} {'semi mean [range]':>24s} {'d_prime':>7s}")
    for f in list(FEATURES) + REPORTED:
        a = [c["features"][f] for c in train["brittle"] if c["features"].get(f) is not None]
        b = [c["features"][f] for c in train["semi"] if c["features"].get(f) is not None]
        if len(a) < 2 or len(b) < 2:
            continue
        sd = math.sqrt((st.variance(a) + st.variance(b)) / 2)
        d = (st.mean(a) - st.mean(b)) / sd if sd > 0 else float("nan")
        print(f"{f:22s} {st.mean(a):8.3f} [{min(a):.2f}, {max(a):.2f}]   {st.mean(b):8.3f} [{min(b):.2f}, {max(b):.2f}]   {d:+7.2f}")
    full, round_only = rule(train, FEATURES), rule(train, ["peak_roundness"])
    print("re-centred thresholds / scales:", {f: (round(t, 3), round(s, 3)) for f, (t, s) in full.items()})
    print(f"\n{'set':28s} {'curves':>6s} {'shipped':>13s} {'P(b|f) shipped':>14s} {'re-centred':>10s} {'roundness':>9s}")
    sets = [("train brittle", argv[1]), ("train semi-brittle", argv[2])]
    sets += [tuple(a.split("=", 1)) for a in argv[3:]]
    for label, folder in sets:
        cs = curves(folder)
        shipped = [c["probability"]["brittle"] / max(1e-12, 1.0 - c["probability"]["ductile"]) for c in cs]
        modes = "".join(c["mode"][0] for c in cs)  # b / s / d per curve
        print(f"{label:28s} {len(cs):6d} {modes:>13s} {st.mean(shipped):14.2f} "
              f"{st.mean(p_brittle(c['features'], full) for c in cs):10.2f} "
              f"{st.mean(p_brittle(c['features'], round_only) for c in cs):9.2f}")


if __name__ == "__main__":
    main(sys.argv)
