#!/usr/bin/env python3
"""The paper's pressure gap (experiments/pressure_gap.sh): the targets' sigma_f by compaction pressure,
the base fit's sigma_f at each pressure, and the diagnosis's verdict and ranking, as Markdown.
Usage: python3 experiments/pressure_gap_table.py OUT"""
import json
import statistics
import sys


def blocks(path):
    """gap_curves.csv: one block per condition, named by its '# condition' line."""
    out, name, rows = [], None, []
    for line in open(path):
        line = line.strip()
        if line.startswith("# condition "):
            if name is not None:
                out.append((name, rows))
            name, rows = line[len("# condition "):], []
        elif line and not line.startswith("dLD"):
            rows.append([float(x) for x in line.split(",")])
    if name is not None:
        out.append((name, rows))
    return out


def main(out):
    conditions = json.load(open(f"{out}/conditions.json"))
    gap = json.load(open(f"{out}/gap/gap.json"))
    curves = dict(blocks(f"{out}/gap/gap_curves.csv"))
    print("| sigma_z | bonds of the targets (E_b / sigma_c) | target sigma_f [MPa], mean +- sd | packing seeds | "
          "base fit: peak of the simulated mean | best refit: peak | condition |")
    print("|---|---|---|---|---|---|---|")
    for c in conditions["conditions"]:
        name = c["name"]
        synth = json.load(open(f"{out}/lab/{name}/synth.json"))
        sf = [r["summary"]["sigma_f_MPa"] for r in synth["replicates"]]
        seeds = ",".join(str(r["packing_seed"]) for r in synth["replicates"])
        rows = curves.get(name) or curves.get(name + " (held out)") or []
        base = max(r[3] for r in rows) if rows else float("nan")
        best = max(r[4] for r in rows) if rows and rows[0][4] == rows[0][4] else float("nan")
        held = "held out" if name == conditions.get("held_out") else "fitted"
        print(f"| {name} | {synth['E_b_MPa']:g} / {synth['sigma_c_MPa']:g} MPa | {statistics.mean(sf):.3f} +- "
              f"{statistics.stdev(sf):.3f} | {seeds} | {base:.3f} | "
              + ("-" if best != best else f"{best:.3f}") + f" | {held} |")
    print()
    b = {p["name"]: p for p in gap["base_fit"]["parameters"]}
    print(f"Base fit (constant bonds over the fitted pressures): E_b {b['E_b']['value']:.1f} +- {b['E_b']['sigma']:.1f} MPa, "
          f"sigma_c {b['sigma_c']['value']:.3f} +- {b['sigma_c']['sigma']:.3f} MPa; weighted RMS misfit "
          f"{gap['base_fit']['weighted_rms']:.3f} fitted, {gap['held_out']['weighted_rms_base']:.3f} held out; "
          f"{gap['evaluations']['base_fit']} + {gap['evaluations']['beyond_base']} DEM evaluations.")
    print()
    v = gap["verdict"]
    print(f"Verdict: **{v['effect']}**" + (f" ({v['reason']})" if "reason" in v else
          f", shrink {100 * v['shrink_fitted']:.1f} % fitted, {100 * v['shrink_held_out']:.1f} % held out"))
    print()
    print("| effect | screening: explains beyond E_b, sigma_c | noise z | refit: shrink fitted | shrink held out | drop z | refitted parameters | note |")
    print("|---|---|---|---|---|---|---|---|")
    for r in gap["ranking"]:
        s = r.get("screen", {})
        f = r.get("refit")
        pars = "; ".join(f"{p['name']} {p['value']:.4g} +- {p.get('sigma', 0):.2g}" for p in f["parameters"]) if f else "-"
        cells = [r["effect"], f"{100 * s['fraction']:.2f} %" if "fraction" in s else "-",
                 f"{s['z']:.2f}" if "z" in s else "-",
                 f"{100 * f['shrink_fitted']:.1f} %" if f else "-", f"{100 * f['shrink_held_out']:.1f} %" if f else "-",
                 f"{f['drop_z']:.1f}" if f else "-", pars, r.get("note", "")[:140]]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1])
