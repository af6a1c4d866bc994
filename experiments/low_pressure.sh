#!/usr/bin/env bash
# Why the 1 MPa tablet misses Fig. 14 (README "Validation against the paper"): 2,000-particle tablets
# up to their bonds (the diametral stage stops at dL/D 1e-4), packing seeds 1-3, one run at a time on
# one thread. The default protocol at the Fig. 14 pressures, then at 1 MPa each candidate: the piston
# at its speed from the fill, settling under gravity (sample.settle), a stiffer adhesion, a slower
# unloading, a lighter density scale; and bonds across small gaps (engine.bond.contact_radius_factor)
# formed on the relaxed tablets. Writes $OUT/low_pressure.md. Usage: bash experiments/low_pressure.sh
# (finished runs are reused; about an hour on one core).
set -euo pipefail
cd "$(dirname "$0")/.."
[ -n "${NO_BUILD:-}" ] || bash scripts/build.sh >/dev/null
bin=./build/app/agglofit
OUT=${OUT:-out/low_pressure}
mkdir -p "$OUT"
common=(--threads 1 --quiet --no-vtk --set sample.particles=2000 --set diametral.max_dLD=0.0001 --set diametral.seating_sigma1_Pa=0)

tablet() {  # name, sigma_z [MPa], seed, then --set arguments
  local name=$1 p=$2 seed=$3; shift 3
  [ -f "$OUT/$name/summary.json" ] && return
  echo "== $name" >&2
  OMP_NUM_THREADS=1 nice -n 10 $bin simulate --out "$OUT/$name" "${common[@]}" --set sample.seed="$seed" \
    --set compaction.sigma_z_Pa="${p}e6" "$@" >/dev/null 2>"$OUT/$name.log"
}
resumed() {  # name, the tablet it continues, its checkpoint, then --set arguments
  local name=$1 base=$2 ckpt=$3; shift 3
  [ -f "$OUT/$name/summary.json" ] && return
  echo "== $name" >&2
  local p seed
  p=$(python3 -c "import json; print(json.load(open('$OUT/$base/summary.json'))['scenario']['compaction']['sigma_z_Pa'])")
  seed=$(python3 -c "import json; print(json.load(open('$OUT/$base/summary.json'))['scenario']['sample']['seed'])")
  OMP_NUM_THREADS=1 nice -n 10 $bin simulate --from "$OUT/$base/checkpoints/$ckpt" --out "$OUT/$name" "${common[@]}" \
    --set sample.seed="$seed" --set compaction.sigma_z_Pa="$p" "$@" >/dev/null 2>"$OUT/$name.log"
}

slow=(--set unloading.piston_speed_m_s=1e-5 --set relaxation.die_release_speed_m_s=1e-3)
for s in 1 2 3; do
  for p in 1 21 38 76 114 153; do tablet base_p${p}_s$s $p $s; done
  tablet slowfill_p1_s$s 1 $s --set compaction.approach_until_sigma_z_Pa=0
  tablet settle_p1_s$s 1 $s --set 'sample.settle={"gravity_m_s2":9.81e-3}'
  resumed unl1e5_p1_s$s base_p1_s$s 2_compaction.ckpt "${slow[@]}"
done
tablet kc2_p1_s1 1 1 --set engine.contact.adhesion_energy_density_Pa=9.549e6
tablet kc10_p1_s1 1 1 --set engine.contact.adhesion_energy_density_Pa=4.775e7
tablet dens1e4_p1_s1 1 1 --set engine.material.density_scale=1e4 --set engine.time_step_s=3e-7
resumed unl1e4_p1_s1 base_p1_s1 2_compaction.ckpt --set unloading.piston_speed_m_s=1e-4 --set relaxation.die_release_speed_m_s=1e-3
resumed unl1e4_p21_s1 base_p21_s1 2_compaction.ckpt --set unloading.piston_speed_m_s=1e-4 --set relaxation.die_release_speed_m_s=1e-3
for s in 1 2 3; do
  for p in 1 21 38 76 114 153; do
    resumed cr1.01_base_p${p}_s$s base_p${p}_s$s 4_relaxation.ckpt --set engine.bond.contact_radius_factor=1.01
  done
  for f in 1.01 1.02; do resumed cr${f}_unl1e5_p1_s$s unl1e5_p1_s$s 4_relaxation.ckpt "${slow[@]}" --set engine.bond.contact_radius_factor=$f; done
done
resumed cr1.02_base_p153_s1 base_p153_s1 4_relaxation.ckpt --set engine.bond.contact_radius_factor=1.02
# The whole diametral test of the 153 MPa tablet (seed 1) with and without the contact radius: sigma_f.
for f in 1 1.01; do
  resumed full153_cr${f} base_p153_s1 4_relaxation.ckpt --set engine.bond.contact_radius_factor=$f \
    --set diametral.max_dLD=0.1 --set diametral.seating_sigma1_Pa=5e3
done
python3 experiments/low_pressure_table.py "$OUT" | tee "$OUT/low_pressure.md"
