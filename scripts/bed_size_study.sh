#!/usr/bin/env bash
# The bed-size study of docs/splash-validation.md ("A bed too shallow for
# its splash"); MODEL.md section 1: the splash bed must be wide and deep
# enough that the result does not depend on its size. The statistics of
# `aeolian splash-validation` (100 impacts per condition over 4 beds):
# * 2D, configs/table_wide.toml's DEM: its 40 D x 6-layer bed, twice as
#   wide, twice as deep, both, and 18 and 24 layers deep (the 12-layer bed
#   is the shipped default's, configs/table_default.toml);
# * 3D, configs/table_3d.toml's DEM (that of the shipped 3D alternative,
#   configs/table_3d_wide.toml): its 20 x 8 D x 5-layer bed and twice as
#   deep, at the two conditions where depth matters in 2D.
# The configs are read for their [dem] only; their tables
# (data/splash_table_wide.h5, data/splash_table_3d.h5) are no longer shipped
# and not needed (data/README.md).
# Prints one table per dimension (JSON and plots in out/bedsize/<dim>-<bed>/).
#
#   bash scripts/bed_size_study.sh [aeolian binary] [2d|3d|both] [impacts]
set -euo pipefail
bin=${1:-target/release/aeolian}
which=${2:-both}
impacts=${3:-100}
out=out/bedsize
mkdir -p "$out"
# one splash-validation run into $out/<name>, skipped when it is done:
# run NAME CONFIG ANGLES SPEEDS [--set KEY=VALUE ...]
run() {
    local dir="$out/$1" config=$2 angles=$3 speeds=$4
    shift 4
    [ -f "$dir/validation.json" ] && return 0
    "$bin" splash-validation --config "$config" --impacts "$impacts" --beds 4 \
        --angles "$angles" --speeds "$speeds" "$@" --out "$dir" > "$dir.log" 2>&1
}
run2d() { # width layers
    run "2d-$1x$2" configs/table_wide.toml 10,40,90 5,10,40 \
        --set dem.bed.width="$1" --set dem.bed.layers="$2"
}
run3d() { # width span layers
    run "3d-$1x$2x$3" configs/table_3d.toml 90 40 \
        --set dem.bed.width="$1" --set dem.bed.span="$2" --set dem.bed.layers="$3"
}
if [ "$which" != 3d ]; then
    run2d 40 6; run2d 80 6; run2d 40 12; run2d 80 12; run2d 40 18; run2d 40 24
fi
if [ "$which" != 2d ]; then
    run3d 20 8 5; run3d 20 8 10
fi
python3 - "$out" <<'PY'
import json, sys, os, glob
out = sys.argv[1]
def f(x, e=None, p=3):
    if x is None or x != x:
        return "-"
    return f"{x:.{p}f}" + (f" ({e:.{p}f})" if e is not None and e == e else "")
for dim in ("2d", "3d"):
    runs = sorted(glob.glob(f"{out}/{dim}-*/validation.json"))
    if not runs:
        continue
    print(f"\n{dim}: bed | condition | P_reb | e | theta_re (mean; of means) | N_ej")
    for path in runs:
        bed = os.path.basename(os.path.dirname(path))[3:]
        j = json.load(open(path))
        rows = [(f"V=26 a={c['angle']:g}", c) for c in j["angle_sweep"]]
        rows += [(f"V={c['speed']:g} a=10", c) for c in j["speed_sweep"]]
        for name, c in rows:
            print(f"{bed} | {name} | {f(c['rebound_probability'], c['rebound_probability_se'], 2)} | "
                  f"{f(c.get('restitution_mean'), c.get('restitution_se'))} | "
                  f"{f(c.get('rebound_angle_mean'), c.get('rebound_angle_se'), 1)}; {f(c.get('rebound_angle_of_means'), None, 1)} | "
                  f"{f(c['ejecta_mean'], c['ejecta_se'], 2)}")
PY
