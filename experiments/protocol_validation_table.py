"""Collects the runs of protocol_validation.sh into validation.md and validation.json."""
import csv, json, math, sys

from fig14_exponent import exponent

out, pressures = sys.argv[1], [float(p) for p in sys.argv[2:]]
paper_bcn = {1: 4.9, 21: 5.3, 38: 5.6, 57: 5.8, 76: 6.1, 95: 6.3, 116: 6.5, 134: 6.7, 153: 6.8}
paper_rb = {1: 1, 21: 3.8, 38: 4.8, 57: 5.7, 76: 6.4, 95: 6.9, 116: 7.4, 134: 7.8, 153: 8.2}
load = lambda d: json.load(open(f"{out}/{d}/summary.json"))


def curve(d):
    rows = list(csv.DictReader(open(f"{out}/{d}/curve.csv")))
    x = [float(r["dLD"]) for r in rows]; y = [float(r["sigma1_MPa"]) for r in rows]
    k = max(range(len(y)), key=y.__getitem__)
    # the steepest fall of sigma_1 over any 0.005 of dL/D after the peak, relative to the peak
    steepest, j = 0.0, k
    for i in range(k, len(y)):
        while j < len(y) and x[j] <= x[i] + 0.005:
            j += 1
        steepest = max(steepest, (y[i] - min(y[i:j])) / y[k])
    return {"sigma_f_MPa": y[k], "dLD_at_peak": x[k], "steepest_drop_per_0.005": steepest, "end_dLD": x[-1]}


import os
res = {"pressures": [], "failed": {}, "fig11": {}, "velocity": {}}
for p in pressures:
    if os.path.exists(f"{out}/p{p:g}/failed.txt"):
        res["failed"][f"{p:g}"] = open(f"{out}/p{p:g}/failed.txt").read().strip().splitlines()[0].replace("agglofit: error: ", "")
        continue
    s = load(f"p{p:g}")
    res["pressures"].append({"sigma_z_MPa": p, "porosity_in_die": s["porosity_in_die"], "BCN": s["BCN_initial"],
                             "porosity_in_die_occupied": s["porosity_in_die_occupied"], "BCN_interior": s["BCN_interior"],
                             "deep_contacts": s["contacts_deeper_than_smaller_radius_in_die"],
                             "contacts": s["contacts_in_die"],
                             "max_overlap_over_r": s["max_overlap_over_smaller_radius_in_die"],
                             "rb_um": s["rb_um"], "bond_area_um2": s["bond_area_um2"], "CN_relaxed": s["CN_relaxed"],
                             "paper_BCN": paper_bcn.get(int(p)), "paper_rb_um": paper_rb.get(int(p))})
xs = [r["sigma_z_MPa"] for r in res["pressures"]]
res["alpha_bond_area"] = exponent(xs, [r["bond_area_um2"] for r in res["pressures"]])
res["beta_BCN"] = exponent(xs, [r["BCN"] for r in res["pressures"]])
res["beta_BCN_interior"] = exponent(xs, [r["BCN_interior"] for r in res["pressures"]])
for m in ["brittle", "semi_brittle", "ductile"]:
    res["fig11"][m] = curve(m)
    prof = list(csv.DictReader(open(f"{out}/{m}/profile_sigma_x.csv")))
    centre = [float(r["sigma_x_MPa"]) for r in prof if abs(float(r["y_over_D"])) <= 0.1]
    edge = [float(r["sigma_x_MPa"]) for r in prof if abs(float(r["y_over_D"])) >= 0.4]
    res["fig11"][m]["sigma_x_centre_MPa"] = sum(centre) / len(centre)
    res["fig11"][m]["sigma_x_near_platens_MPa"] = sum(edge) / len(edge)
for v in ["v1e-4", "v1e-3"]:
    res["velocity"][v] = load(v)["sigma_f_MPa"]
res["velocity"]["increase"] = res["velocity"]["v1e-3"] / res["velocity"]["v1e-4"] - 1
res["base"] = {k: v for k, v in load("p153").items() if k != "scenario"}
json.dump(res, open(f"{out}/validation.json", "w"), indent=2)

P = ["| sigma_z [MPa] | in-die porosity (sum of spheres / occupied volume) | BCN whole / interior (paper) | "
     "r_b [um] (paper) | contacts deeper than the smaller radius (max delta / r) |", "|---|---|---|---|---|"]
for r in res["pressures"]:
    P.append(f"| {r['sigma_z_MPa']:g} | {r['porosity_in_die']:.3f} / {r['porosity_in_die_occupied']:.3f}"
             f"{' (paper < 0.1)' if r['sigma_z_MPa'] == 153 else ''} | {r['BCN']:.2f} / {r['BCN_interior']:.2f} "
             f"({r['paper_BCN']}) | {r['rb_um']:.2f} ({r['paper_rb_um']}) | {r['deep_contacts']} of {r['contacts']} "
             f"({r['max_overlap_over_r']:.2f}) |")
L = ["| quantity | paper | agglofit |", "|---|---|---|"]
L.append(f"| Eq. 14 exponent of Delta A^b (from {xs[0]:g} MPa) | 0.794 | {res['alpha_bond_area']:.3f} |")
L.append(f"| Eq. 15 exponent of Delta BCN (from {xs[0]:g} MPa): whole / interior | 0.725 | {res['beta_BCN']:.3f} / {res['beta_BCN_interior']:.3f} |")
for m, shape in [("brittle", "sharp post-peak drop"), ("semi_brittle", "round peak"), ("ductile", "plateau")]:
    c = res["fig11"][m]
    L.append(f"| Fig. 11 {m}: {shape} | - | sigma_f {c['sigma_f_MPa']:.3f} MPa at dL/D {c['dLD_at_peak']:.4f}; "
             f"steepest fall {100 * c['steepest_drop_per_0.005']:.0f} % of the peak per 0.005 of dL/D; "
             f"sigma_x centre {c['sigma_x_centre_MPa']:+.3f}, near platens {c['sigma_x_near_platens_MPa']:+.3f} MPa |")
L.append(f"| sigma_f at 1e-3 vs 1e-4 m/s (sigma_c 10, E_b 200 MPa) | +4 % (vs 1e-5) | "
         f"{100 * res['velocity']['increase']:+.1f} % ({res['velocity']['v1e-4']:.3f} -> {res['velocity']['v1e-3']:.3f} MPa) |")
for p, why in res["failed"].items():
    L.append(f"| sigma_z = {p} MPa | - | run failed: {why} |")
b = res["base"]
L.append(f"| default scenario (PS, 153 MPa, E_b 220, sigma_c 12 MPa): sigma_f | 0.84 +- 0.10 (lab) | {b['sigma_f_MPa']:.3f} MPa |")
L.append(f"| bond shear / tension force at the peak (default scenario) | 0.35-0.47 | "
         f"{b['bond_shear_to_tension_force_ratio_at_peak']:.2f} |")
seat = {m: load(m)["seating"] for m in ["p153", "brittle", "semi_brittle", "ductile"]}
res["seating"] = seat
L.append("| seating: top/bottom force difference before the peak; largest fall before the peak (PS, brittle, "
         "semi-brittle, ductile) | - | " + "; ".join(f"{100 * v['force_imbalance_before_peak']:.1f} %, "
                                                    f"{100 * v['pre_peak_drop_over_peak']:.1f} %" for v in seat.values()) + " |")
json.dump(res, open(f"{out}/validation.json", "w"), indent=2)
text = "\n".join(P) + "\n\n" + "\n".join(L) + "\n"
open(f"{out}/validation.md", "w").write(text)
print(text)
