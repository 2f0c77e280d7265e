#!/usr/bin/env python3
"""The damage study's figures beyond sweep.md (docs/ARTICLE.md "Results: the study with the
damage model"): per case the means of the physical quantities, the resolution set against the
issue's convergence targets, the deepest damaged sector of each realisation at the four
resolutions, and the comparisons significant after Holm over the whole study.

    python3 bench/damage_study_table.py STUDY_DIR

STUDY_DIR is an ikspes-sweep folder of examples/article/damage.sweep.json (sweep.json and the
run folders' report.json)."""
import json
import sys
from pathlib import Path

study = Path(sys.argv[1])
j = json.loads((study / "sweep.json").read_text())
cases = {c["name"]: c for c in j["cases"]}
Q = [("damaged_area_m2", "zone (m²)"), ("damaged_depth_m", "depth (m)"),
     ("damage_weighted_area_m2", "Σ D V (m²)"), ("fracture_energy_j_per_m", "energy (J/m)"),
     ("failed_area_m2", "failed (m²)")]


def mean(c, q):
    if q == "damaged_depth_m":
        return c["tunnels"][0]["damaged_depth_m"]["mean"]
    return c["physical"][q]["mean"]


print("## Means per case\n")
print("| case | " + " | ".join(n for _, n in Q) + " | settled | runs |")
print("|---" * (len(Q) + 3) + "|")
for s in j["sets"]:
    for n in s["cases"]:
        c = cases[n]
        print(f"| {n} | " + " | ".join(f"{mean(c, q):.4g}" for q, _ in Q) +
              f" | {c['settled']} / {c['n']} | {c['shares_runs_with'] or 'own'} |")

res = ["res-40000", "res-62500", "res-90000", "res-160000"]
if all(r in cases for r in res):
    print("\n## Resolution (case A1): the issue's targets\n")
    print("| quantity | " + " | ".join(res) + " | 90 000 vs 160 000 (≤ 10 %) | 40 000 vs 160 000 (≤ 20 %) |")
    print("|---" * (len(res) + 3) + "|")
    for q, name in Q[:4]:
        v = [mean(cases[r], q) for r in res]
        fine = (v[2] - v[3]) / v[3] * 100
        coarse = (v[0] - v[3]) / v[3] * 100
        print(f"| {name} | " + " | ".join(f"{x:.4g}" for x in v) +
              f" | {fine:+.1f} % ({'met' if abs(fine) <= 10 else 'not met'}) | "
              f"{coarse:+.1f} % ({'met' if abs(coarse) <= 20 else 'not met'}) |")
    print("\n## Deepest damaged sector per realisation (o'clock)\n")
    print("| realisation | " + " | ".join(res) + " | the same at all four |")
    print("|---" * (len(res) + 2) + "|")
    same = 0
    within = 0
    for k in range(1, j["cases"][0]["n"] + 1):
        hours = []
        for r in res:
            run = cases[r]["shares_runs_with"] or r
            rep = json.loads((study / run / f"seed-{k}" / "report.json").read_text())
            hours.append(rep["tunnels"][0]["damaged"]["hour"])
        ok = len(set(hours)) == 1
        same += ok
        # within one sector of the first, either end of the same axis (h and h + 6) counted
        axis = lambda h: min((h - hours[3]) % 12, (hours[3] - h) % 12, (h - hours[3] - 6) % 12,
                             (hours[3] + 6 - h) % 12)
        within += all(axis(h) <= 1 for h in hours)
        print(f"| {k} | " + " | ".join(str(h) for h in hours) + f" | {'yes' if ok else 'no'} |")
    print(f"\nthe same sector at all four: {same} of {j['cases'][0]['n']}; on the same axis "
          f"within one sector (either end): {within}")

print("\n## Significant after Holm over the whole study (paired t-test)\n")
print("| set | quantity | a | b | mean a − b | p (paired) | p (Holm, study) |")
print("|---|---|---|---|---|---|---|")
for c in j["comparisons"]:
    if c.get("significant_paired_study"):
        print(f"| {c['set']} | {c['quantity']} | {c['a']} | {c['b']} | {c['difference']:.4g} | "
              f"{c['p_paired']:.3g} | {c['p_paired_holm_study']:.3g} |")
print(f"\ncomparisons in the study: {len(j['comparisons'])}")
