#!/usr/bin/env bash
# The convergence study of docs/splash-validation.md ("Impacts per cell"):
# the steady state on the first 8, 16, 32 and all 64 impacts per cell of the
# table (default: the shipped data/splash_table.h5, 64 impacts per cell; it
# ran on data/splash_table_wide.h5, 32 impacts, no longer shipped: rebuild
# it with `aeolian table --config configs/table_wide.toml`;
# `steady.table_impacts`; the first k impacts of a cell are
# the impacts a build with `realizations = k` runs), each with the
# bootstrap over the table's impacts (`steady.splash_replicas`), so that
# every Q, u*_it, saltation impact speed and flux e-folding height carries
# its uncertainty (z_q: the fit's error and the replicas' spread; the
# saltation impact speed: the replicas' spread). Prints the comparison table
# (JSON in out/doubling/).
#
#   bash scripts/doubling_study.sh [aeolian binary] [replicas] [table] [config] [impacts]
#
# `config` (default: the built-in one) must have the table's physics and
# dimension (a 3D table: its own config); `impacts` lists the first-k
# subsets to run, 0 meaning all (default "8 16 32 0", for 64-impact tables
# such as the default; "8 16 0" for a 32-impact table; "8 0" for a 16-impact
# table such as data/splash_table_3d_wide.h5, with --config
# configs/default_3d.toml).
set -euo pipefail
bin=${1:-target/release/aeolian}
reps=${2:-8}
table=${3:-data/splash_table.h5}
config=${4:-}
ks=${5:-8 16 32 0}
out=out/doubling
mkdir -p "$out"
cfg_args=()
if [ -n "$config" ]; then cfg_args=(--config "$config"); fi
for k in $ks; do
    "$bin" run "${cfg_args[@]}" --set steady.table="$table" --set steady.table_impacts=$k --set steady.splash_replicas=$reps \
        --out "$out/k$k" --json > "$out/k$k.json"
done
python3 - "$out" $ks <<'PY'
import json, sys, math
out = sys.argv[1]
ks = [int(k) for k in sys.argv[2:]]
runs = {k: json.load(open(f"{out}/k{k}.json")) for k in ks}
name = {k: (str(k) if k else "all") for k in ks}
def f(x, e=None, p=4):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.{p}g}" if e is None else f"{x:.{p}g} +- {e:.2g}"
print("| impacts per cell | u*_it [m/s] | " + " | ".join(f"Q({u}) [kg/m/s]" for u in runs[ks[-1]]["u_star"]) + " |")
print("|---" * (2 + len(runs[ks[-1]]["u_star"])) + "|")
for k, r in runs.items():
    th = f(r["impact_threshold"], r["impact_threshold_error"])
    qs = [f(q, e, 3) for q, e in zip(r["Q"], r["Q_error"])]
    print(f"| {name[k]} | {th} | " + " | ".join(qs) + " |")
print()
print("| impacts per cell | u* [m/s] | saltation impact speed [m/s] | angle [deg] | z_q [cm] | clamped | converged |")
print("|---|---|---|---|---|---|---|")
for k, r in runs.items():
    for i, u in enumerate(r["u_star"]):
        zq, ze = r["flux_efold_height"][i], r["flux_efold_height_error"][i]
        zq_s = "-" if zq is None else f"{100*zq:.2f} +- {100*ze:.2f}"
        vs, vse = r["saltation_impact_speed"][i], r.get("saltation_impact_speed_spread", [None] * 99)[i]
        print(f"| {name[k]} | {u} | {f(vs, vse, 3)} | "
              f"{f(r['saltation_impact_angle'][i], None, 3)} | {zq_s} | "
              f"{100*r['splash_clamped_fraction'][i]:.2f} % | {r['converged'][i]} |")
PY
