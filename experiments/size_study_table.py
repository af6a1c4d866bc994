"""Collects the synth.json files of size_study.sh into size_study.md and size_study.json (mean +- sd over
the packings)."""
import json, statistics, sys

out, sizes = sys.argv[1], [int(n) for n in sys.argv[2:]]
rows = {}
for n in sizes:
    rows[n] = []
    for r in json.load(open(f"{out}/N{n}/synth.json"))["replicates"]:
        s = r["summary"]
        rows[n].append({"seed": r["packing_seed"], "porosity": s["porosity_in_die"],
                        "porosity_occupied": s["porosity_in_die_occupied"], "BCN": s["BCN_initial"],
                        "BCN_interior": s["BCN_interior"], "rb_um": s["rb_um"], "sigma_f_MPa": s["sigma_f_MPa"],
                        "dLD_at_peak": s["dLD_at_peak"], "imbalance": s["seating"]["force_imbalance_before_peak"],
                        "pre_peak_drop": s["seating"]["pre_peak_drop_over_peak"],
                        "wall_s": s["wall_seconds_total"]})
json.dump(rows, open(f"{out}/size_study.json", "w"), indent=2)


def ms(v, f):
    return f"{statistics.mean(v):{f}} +- {statistics.stdev(v):{f}}" if len(v) > 1 else f"{v[0]:{f}}"


L = ["| N | packing seeds | in-die porosity: sum of spheres / occupied volume | BCN: whole / interior | r_b [um] | "
     "sigma_f [MPa] | dL/D at the peak | before the peak: largest force difference / fall | wall s per tablet |",
     "|---" * 9 + "|"]
for n in sizes:
    r = rows[n]
    col = lambda k: [x[k] for x in r]
    L.append(f"| {n:,} | {', '.join(str(x['seed']) for x in r)} | {ms(col('porosity'), '.3f')} / "
             f"{ms(col('porosity_occupied'), '.3f')} | {ms(col('BCN'), '.2f')} / {ms(col('BCN_interior'), '.2f')} | "
             f"{ms(col('rb_um'), '.2f')} | {ms(col('sigma_f_MPa'), '.3f')} | {ms(col('dLD_at_peak'), '.4f')} | "
             f"{100 * max(col('imbalance')):.1f} % / {100 * max(col('pre_peak_drop')):.1f} % | {ms(col('wall_s'), '.0f')} |")
L += ["", "paper (120,000 particles): in-die porosity < 0.1, BCN 6.8, r_b 8.2 um; lab sigma_f 0.84 +- 0.10 MPa"]
open(f"{out}/size_study.md", "w").write("\n".join(L) + "\n")
print("\n".join(L))
