#!/usr/bin/env python3
"""The blind twins' recovery table (experiments/blind_twins.sh): one row per pair folder OUT/Eb<E>_sc<S>,
the fitted value against the truth in per cent and in the fit's own 1-sigma, and the targets (E_b 20 %,
sigma_c 10 %)."""
import json
import pathlib
import re
import sys

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/blind_twins")
print("| truth E_b / sigma_c [MPa] | fitter | E_b [MPa] | off | sigma_c [MPa] | off | evaluations (DEM runs) | wall | targets |")
print("|---|---|---|---|---|---|---|---|---|")


def with_sigma(value, sigma, truth, fmt):
    """The value +- its 1-sigma, and the miss in per cent and in sigma; a null 1-sigma (a parameter the
    data do not determine) is said, not divided by."""
    if sigma is None:
        return f"{value:{fmt}} (1-sigma unavailable) | {100 * (value / truth - 1):+.1f} %"
    return f"{value:{fmt}} +- {sigma:{fmt}} | {100 * (value / truth - 1):+.1f} % ({(value - truth) / sigma:+.1f} sigma)"


for d in sorted(out.glob("Eb*_sc*")):
    m = re.fullmatch(r"Eb([0-9.]+)_sc([0-9.]+)", d.name)
    fit = d / "fit" / "fit.json"
    if not m or not fit.exists():
        continue
    te, ts = float(m.group(1)), float(m.group(2))
    f = json.loads(fit.read_text())
    e, s = f["E_b_MPa"], f["sigma_c_MPa"]
    met = "E_b %s, sigma_c %s" % ("met" if abs(e / te - 1) <= 0.2 else "missed", "met" if abs(s / ts - 1) <= 0.1 else "missed")
    print(f"| {te:g} / {ts:g} | {f['method']} | {with_sigma(e, f['E_b_MPa_sigma'], te, '.0f')} "
          f"| {with_sigma(s, f['sigma_c_MPa_sigma'], ts, '.2f')} "
          f"| {f['evaluations']} ({f['simulations']}) | {f['wall_seconds'] / 60:.0f} min | {met} |")
