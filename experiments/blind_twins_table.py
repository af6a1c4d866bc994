#!/usr/bin/env python3
"""The blind twins' recovery table (experiments/blind_twins.sh): one row per pair folder OUT/Eb<E>_sc<S>,
the fitted value against the truth in per cent and in the fit's own 1-sigma, and the targets (E_b 20 %,
sigma_c 10 %)."""
import json
import pathlib
import re
import sys

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/blind_twins")
print("| truth E_b / sigma_c [MPa] | E_b [MPa] | off | sigma_c [MPa] | off | evaluations (DEM runs) | wall | targets |")
print("|---|---|---|---|---|---|---|---|")
for d in sorted(out.glob("Eb*_sc*")):
    m = re.fullmatch(r"Eb([0-9.]+)_sc([0-9.]+)", d.name)
    fit = d / "fit" / "fit.json"
    if not m or not fit.exists():
        continue
    te, ts = float(m.group(1)), float(m.group(2))
    f = json.loads(fit.read_text())
    e, se, s, ss = f["E_b_MPa"], f["E_b_MPa_sigma"], f["sigma_c_MPa"], f["sigma_c_MPa_sigma"]
    de, ds = e / te - 1, s / ts - 1
    met = "E_b %s, sigma_c %s" % ("met" if abs(de) <= 0.2 else "missed", "met" if abs(ds) <= 0.1 else "missed")
    print(f"| {te:g} / {ts:g} | {e:.0f} +- {se:.0f} | {100 * de:+.0f} % ({(e - te) / se:+.1f} sigma) "
          f"| {s:.2f} +- {ss:.2f} | {100 * ds:+.1f} % ({(s - ts) / ss:+.1f} sigma) "
          f"| {f['evaluations']} ({f['simulations']}) | {f['wall_seconds'] / 60:.0f} min | {met} |")
