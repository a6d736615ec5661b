#!/usr/bin/env bash
# The grain-size study of docs/default-table.md ("Other grain sizes"): the
# DEM splash of the default table's bed (configs/table_default.toml) at the
# most-queried speeds and angles (crates/steady/examples/query_weights.rs), at
# tau* = 0 and 0.05, built as small tables for 150 um and 400 um quartz in
# air, compared cell by cell with the shipped 250 um table
# (scripts/compare_tables.py: each statistic's difference in combined
# standard errors). The DEM has no viscosity and a constant C_D, so in its
# units the splash should not depend on the grain size at a fixed density
# ratio (docs/model.md §0.1): the study tests that invariance of the code.
# A 250 um table on the same small grid is the control: against the shipped
# table it shows the sampling noise of two independent sets of impacts.
#
#   bash scripts/grain_size_study.sh [aeolian binary] [python]
set -euo pipefail
bin=${1:-target/release/aeolian}
py=${2:-python3}
out=out/grain_size
mkdir -p "$out"
for d in 1.5e-4 4e-4 2.5e-4; do
    if [ ! -f "$out/table_$d.h5" ]; then
        "$bin" table --config configs/table_default.toml \
            --set physics.diameter=$d \
            --set 'table.speeds=[3.0, 10.0, 40.0]' --set 'table.angles=[12.0, 25.0, 45.0]' \
            --set 'table.shields=[0.0, 0.05]' \
            --out "$out/table_$d.h5" --cells-dir "$out/cells_$d" --resume
    fi
done
# against the shipped table (other random aim points: the sampling noise)
"$py" scripts/compare_tables.py data/splash_table.h5 "$out/table_1.5e-4.h5" "$out/table_4e-4.h5" "$out/table_2.5e-4.h5"
# against 250 um on the same grid, seed and streams: the same aim points and
# beds, so what differs is the grain size alone (and the rounding it brings)
"$py" scripts/compare_tables.py "$out/table_2.5e-4.h5" "$out/table_1.5e-4.h5" "$out/table_4e-4.h5"
