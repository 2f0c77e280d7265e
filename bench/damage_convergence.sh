#!/usr/bin/env bash
# The damage model at tunnel scale over resolutions (issue 15 item 4): the base case (the default
# scene: damage model, random-field strengths) at particle spacings 0.5, 0.4, 1/3 and 0.25 m,
# realisations 1..R (heterogeneity.seed = fissures.seed = k: realisation k is the same rock and
# fissures at every spacing), the run stage to the same simulated time (0.108 s, the 3000 steps
# of the 40 000-particle default). Per run: the damaged area (D > 0) and the damage-weighted
# area sum D V (m^2), the failed area (D >= 0.99), the deepest damage from the wall (m) and its
# clock direction, the energy dissipated (history.csv fracture_energy, J/m), the wall time.
# Analysis (decided before the runs): per realisation the finest spacing is the reference;
# means over the realisations compared between the two finest (target within 10 %) and 0.5 m
# against 0.25 m (within 20 %).
#   bench/damage_convergence.sh BUILD_DIR OUT.csv R [extra --set options]
set -euo pipefail
build=${1:?build dir}; out=${2:?output csv}; reps=${3:?realisations}; shift 3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "per_side,spacing,seed,particles,damaged_m2,damage_weighted_m2,failed_m2,max_depth_m,deepest_clock,fracture_energy_j_per_m,wall_s" > "$out"
for k in $(seq 1 "$reps"); do
  for n in 200 250 300 400; do
    run="$work/run"
    rm -rf "$run"
    sets=(--set "discretisation.particles_per_side=$n" --set "heterogeneity.seed=$k"
          --set "fissures.seed=$k" --set stages.2.steps=100000000 --set stages.2.duration=0.108
          --set output.every=100000000 --set output.history_every=100 --set output.checkpoint_every=0 "$@")
    "$build/tools/ikspes-seed" -o "$run" "${sets[@]}" > "$work/seed.log" 2>&1
    t0=$(date +%s.%N)
    "$build/tools/ikspes-solve" -o "$run" > "$work/solve.log" 2>&1
    t1=$(date +%s.%N)
    /usr/bin/python3 - "$run" "$n" "$k" "$t0" "$t1" >> "$out" <<'PY'
import csv, math, os, sys
import vtk
from vtk.util.numpy_support import vtk_to_numpy as v2n
run, n, k = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
wall = float(sys.argv[5]) - float(sys.argv[4])
frames = sorted(f for f in os.listdir(os.path.join(run, "frames")) if f.endswith(".vtu"))
r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName(os.path.join(run, "frames", frames[-1])); r.Update()
g = r.GetOutput(); pd = g.GetPointData()
D = v2n(pd.GetArray("damage")); V = v2n(pd.GetArray("volume")); x = v2n(g.GetPoints().GetData())
radius = 6.2  # the default tunnel (12.4 m circle at the origin)
depth, clock = 0.0, 0
for i in range(len(D)):
    if D[i] > 0:
        d = math.hypot(x[i, 0], x[i, 1]) - radius
        if d > depth:
            depth = d
            ang = math.degrees(math.atan2(x[i, 0], x[i, 1])) % 360  # clockwise from 12 o'clock
            clock = int(ang // 30) % 12 or 12
rows = list(csv.DictReader(open(os.path.join(run, "history.csv"))))
energy = float(rows[-1]["fracture_energy"])
print(f"{n},{100.0 / n:.6g},{k},{len(D)},{V[D > 0].sum():.6g},{(D * V).sum():.6g},"
      f"{V[D >= 0.99].sum():.6g},{depth:.4g},{clock},{energy:.6g},{wall:.1f}")
PY
    tail -1 "$out"
  done
done
