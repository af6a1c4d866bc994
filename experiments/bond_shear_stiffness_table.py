"""Collects bond_shear_stiffness.sh into bond_shear_stiffness.md and .json: per kt_b/kn_b, the six
variants' sigma_f (mean +- sd over the packings) and mode against the lab's, the Fig. 5 sweep and the
bond shear over tension force ratio at the peak."""
import json, statistics, subprocess, sys

out, facts_file, ratios = sys.argv[1], sys.argv[2], sys.argv[3:]
facts = {r["variant"]: r for r in json.load(open(facts_file))["variants_153_MPa"]["rows"]}
runs = {"PS": "ps", "PS steamed": "steamed", "PS + 5% sugar": "sugar_gluten", "PS + 5% sugar, steamed": "sugar_steamed",
        "PS + 5% gluten": "sugar_gluten", "PS + 5% gluten, steamed": "gluten_steamed"}


def ratio(s):
    b = s["bond_forces_at_peak"]
    return b["mean_shear_N"] / b["mean_tension_N"] if b["mean_tension_N"] > 0 else float("nan")


def mode(csvs):
    j = json.loads(subprocess.run(["./build/app/agglofit", "classify", "--json", *csvs], check=True,
                                  capture_output=True, text=True).stdout)
    return (j["combined"] if "combined" in j else j)["mode"]


def ms(v, f):
    return f"{statistics.mean(v):{f}} +- {statistics.stdev(v):{f}}" if len(v) > 1 else f"{v[0]:{f}}"


result, L = {}, []
for r in ratios:
    res = result[r] = {"variants": {}, "fig5": {}, "fig11": {}}
    for variant, name in runs.items():
        reps = json.load(open(f"{out}/kt_{r}/{name}/synth.json"))["replicates"]
        sf = [x["summary"]["sigma_f_MPa"] for x in reps]
        lab, sd = facts[variant]["sigma_f_MPa"]
        m = mode([x["file"] for x in reps])
        paper_mode = facts[variant]["mode"].split(" (")[0]
        res["variants"][variant] = {"sigma_f_MPa": sf, "within_sd": abs(statistics.mean(sf) - lab) <= sd, "mode": m,
                                    "mode_matches": m == paper_mode, "shear_to_tension": [ratio(x["summary"]) for x in reps]}
    for q in ["0.5", "0.75", "1.0", "1.5", "2.0"]:
        s = json.load(open(f"{out}/kt_{r}/fig5_tau_over_sigma_{q}/summary.json"))
        res["fig5"][q] = {"sigma_f_MPa": s["sigma_f_MPa"], "shear_breaks": s["tension_vs_shear_breaks"]["shear"],
                          "breaks": s["bonds_broken"]}
    for sset in ["brittle", "ductile"]:
        s = json.load(open(f"{out}/kt_{r}/fig11_{sset}/summary.json"))
        res["fig11"][sset] = {"sigma_f_MPa": s["sigma_f_MPa"], "shear_to_tension": ratio(s)}
json.dump(result, open(f"{out}/bond_shear_stiffness.json", "w"), indent=2)

L += ["| variant | lab sigma_f [MPa] | paper mode | " + " | ".join(f"kt_b/kn_b {r}: sigma_f, mode" for r in ratios) + " |",
      "|---" * (3 + len(ratios)) + "|"]
for variant in runs:
    lab, sd = facts[variant]["sigma_f_MPa"]
    cells = []
    for r in ratios:
        v = result[r]["variants"][variant]
        cells.append(f"{ms(v['sigma_f_MPa'], '.3f')}{' (in)' if v['within_sd'] else ''}, {v['mode']}")
    L.append(f"| {variant} | {lab:.2f} +- {sd:.2f} | {facts[variant]['mode']} | " + " | ".join(cells) + " |")
L.append("| within the lab's sd / the paper's mode | | | " + " | ".join(
    f"{sum(v['within_sd'] for v in result[r]['variants'].values())} of 6 / "
    f"{sum(v['mode_matches'] for v in result[r]['variants'].values())} of 6" for r in ratios) + " |")
L += ["", "| kt_b/kn_b | Fig. 5 sigma_f [MPa] at tau_c/sigma_c = 0.5, 0.75, 1, 1.5, 2 (shear breaks) | "
      "shear / tension at the peak: PS variants (packings) | Fig. 11 ductile | Fig. 11 brittle |", "|---" * 5 + "|"]
for r in ratios:
    f5 = result[r]["fig5"]
    st = [x for v in result[r]["variants"].values() for x in v["shear_to_tension"]]
    L.append(f"| {r} | " + ", ".join(f"{f5[q]['sigma_f_MPa']:.3f} ({f5[q]['shear_breaks']})" for q in f5) +
             f" | {min(st):.2f}-{max(st):.2f} | {result[r]['fig11']['ductile']['shear_to_tension']:.2f} | "
             f"{result[r]['fig11']['brittle']['shear_to_tension']:.2f} |")
L += ["", "paper: Fig. 5 saturates for tau_c/sigma_c slightly above 1; shear / tension 0.35 (ductile) to 0.47 (brittle)"]
open(f"{out}/bond_shear_stiffness.md", "w").write("\n".join(L) + "\n")
print("\n".join(L))
