"""Tables of experiments/low_pressure.sh: contacts per particle in the die at the peak, after unloading and
after relaxation, the BCN and r_b of each candidate, and the Eq. 14-15 exponents (mean +- sd over seeds)."""
import csv, json, math, os, re, statistics as st, sys

from fig14_exponent import exponent

out = sys.argv[1]
P = [1, 21, 38, 76, 114, 153]
paper_bcn = {1: 4.9, 21: 5.3, 38: 5.6, 76: 6.1, 114: 6.5, 153: 6.8}  # 114: Fig. 14's 116 MPa point
paper_rb = {1: 1.0, 21: 3.8, 38: 4.8, 76: 6.4, 114: 7.4, 153: 8.2}


def run(d):
    f = f"{out}/{d}/summary.json"
    if not os.path.exists(f):
        return None
    s = json.load(open(f))
    unloading = [r for r in csv.DictReader(open(f"{out}/{d}/compaction.csv")) if r["stage"] == "unloading"]
    relax = [t["stop"] for t in s["stages"] if t["stage"] == "relaxation"][0]
    left = round(2 * s["bonds_initial"] / s["BCN_initial"]) if s["BCN_initial"] > 0 else 0
    return {"cn_peak": s["CN_in_die"], "cn_unloaded": float(unloading[-1]["contacts_per_particle"]),
            "cn_relaxed": s["CN_relaxed"], "removed": s["particles"] - left, "bcn": s["BCN_initial"],
            "bcn_in": s["BCN_interior"], "rb": s["rb_um"], "area": s["bond_area_um2"],
            "ke_relax": float(re.search(r"\(peak (\S+) J\)", relax).group(1))}


def ms(v, f="%.2f"):
    v = [x for x in v if x is not None]
    if not v:
        return "-"
    return f % st.mean(v) + (" +- " + f % st.stdev(v) if len(v) > 1 else "")


head = ("| {} | seeds | CN in die at the peak | CN after unloading | CN after relaxation (particles removed of 2,000) "
        "| BCN whole / interior | r_b [um] | peak E_k of the relaxation [J] |\n|---|---|---|---|---|---|---|---|")
print("### 1 MPa (paper: BCN 4.9, r_b 1 um) and 21 MPa (paper: 5.3, 3.8 um)\n")
print(head.format("candidate"))
cands = [("1 MPa, default", "base_p1_s{}", (1, 2, 3)), ("piston at 1e-3 m/s from the fill", "slowfill_p1_s{}", (1, 2, 3)),
         ("settling under gravity", "settle_p1_s{}", (1, 2, 3)), ("k_c x 2", "kc2_p1_s{}", (1,)),
         ("k_c x 10", "kc10_p1_s{}", (1,)), ("unloading at 1e-4 m/s", "unl1e4_p1_s{}", (1,)),
         ("unloading at 1e-5 m/s", "unl1e5_p1_s{}", (1, 2, 3)), ("density scale 1e4", "dens1e4_p1_s{}", (1,)),
         ("unloading at 1e-5 m/s, contact radius 1.01", "cr1.01_unl1e5_p1_s{}", (1, 2, 3)),
         ("unloading at 1e-5 m/s, contact radius 1.02", "cr1.02_unl1e5_p1_s{}", (1, 2, 3)),
         ("21 MPa, default", "base_p21_s{}", (1, 2, 3)), ("21 MPa, unloading at 1e-4 m/s", "unl1e4_p21_s{}", (1,)),
         ("21 MPa, contact radius 1.01", "cr1.01_base_p21_s{}", (1, 2, 3))]
for name, pattern, seeds in cands:
    g = [(s, run(pattern.format(s))) for s in seeds]
    g = [(s, r) for s, r in g if r]
    if not g:
        continue
    R = [r for _, r in g]
    print(f"| {name} | {','.join(str(s) for s, _ in g)} | {ms([r['cn_peak'] for r in R])} | {ms([r['cn_unloaded'] for r in R])} "
          f"| {ms([r['cn_relaxed'] for r in R])} ({ms([r['removed'] for r in R], '%.0f')}) | {ms([r['bcn'] for r in R])} / "
          f"{ms([r['bcn_in'] for r in R])} | {ms([r['rb'] for r in R])} | {ms([r['ke_relax'] for r in R], '%.2g')} |")

variants = {
    "default protocol": lambda p, s: f"base_p{p}_s{s}",
    "1 MPa unloaded at 1e-5 m/s": lambda p, s: f"unl1e5_p1_s{s}" if p == 1 else f"base_p{p}_s{s}",
    "1 MPa unloaded at 1e-5 m/s, contact radius 1.01": lambda p, s: f"cr1.01_unl1e5_p1_s{s}" if p == 1 else f"cr1.01_base_p{p}_s{s}",
}
for name, dirof in variants.items():
    print(f"\n### {name}\n")
    print("| sigma_z [MPa] | BCN whole / interior (paper) | r_b [um] (paper) |\n|---|---|---|")
    for p in P:
        R = [r for r in (run(dirof(p, s)) for s in (1, 2, 3)) if r]
        if R:
            print(f"| {p} | {ms([r['bcn'] for r in R])} / {ms([r['bcn_in'] for r in R])} ({paper_bcn[p]}) | {ms([r['rb'] for r in R])} ({paper_rb[p]}) |")
    for first in (0, 1):
        xs = P[first:]
        a, bw, bi = [], [], []
        for s in (1, 2, 3):
            d = [run(dirof(p, s)) for p in xs]
            if None in d:
                continue
            a.append(exponent(xs, [r["area"] for r in d]))
            bw.append(exponent(xs, [r["bcn"] for r in d]))
            bi.append(exponent(xs, [r["bcn_in"] for r in d]))
        if a:
            print(f"\nfrom {xs[0]} MPa: Eq. 14 exponent {ms(a, '%.3f')} (paper 0.794), Eq. 15 whole {ms(bw, '%.3f')}, "
                  f"interior {ms(bi, '%.3f')} (paper 0.725)")

r = run("cr1.02_base_p153_s1")
if r:
    print(f"\n153 MPa, seed 1, contact radius 1.02: BCN whole / interior {r['bcn']:.2f} / {r['bcn_in']:.2f}, r_b {r['rb']:.2f} um")
for f in ("1", "1.01"):
    d = f"{out}/full153_cr{f}/summary.json"
    if os.path.exists(d):
        s = json.load(open(d))
        print(f"\n153 MPa, seed 1, contact radius {f}: sigma_f {s['sigma_f_MPa']:.3f} MPa, BCN {s['BCN_initial']:.2f}, r_b {s['rb_um']:.2f} um")
