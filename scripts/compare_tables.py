"""Compare splash tables cell by cell: for every node that the first table
(the reference) shares with each other table, each statistic's difference
in combined standard errors, z = (b - a) / sqrt(se_a^2 + se_b^2).

    python scripts/compare_tables.py REFERENCE.h5 OTHER.h5 [OTHER.h5 ...]

The statistics are recomputed from the stored impacts (/samples, layout in
docs/hdf5.md): rebound probability P_reb, restitution e = |v_reb| / V and
rebound angle theta_re (over rebounds), ejecta per impact N_ej, ejection
speed v_ej (over ejecta). Realization r of a cell ran on bed r % beds
(`table.beds` of the stored config), and impacts on one bed are correlated,
so the standard errors are clustered by bed: for a ratio mean
m = sum(y) / sum(n) over the beds g, se^2 = G/(G-1) sum_g (y_g - m n_g)^2 /
(sum n)^2. Prints a Markdown table and a summary of z; with k independent
comparisons about 5 % have |z| > 2 by chance, and the rms of z is about 1.
"""

import math
import sys
import tomllib

import h5py
import numpy as np

NAMES = ["P_reb", "e", "theta_re", "N_ej", "v_ej"]


def clustered(y, n):
    """Ratio mean and its bed-clustered standard error from per-bed sums."""
    y, n = np.asarray(y, float), np.asarray(n, float)
    keep = n > 0
    if n.sum() == 0:
        return math.nan, math.nan
    m = y.sum() / n.sum()
    g = int(keep.sum())
    if g < 2:
        return m, math.nan
    se2 = g / (g - 1) * np.sum((y[keep] - m * n[keep]) ** 2) / n.sum() ** 2
    return m, math.sqrt(se2)


def load(path):
    with h5py.File(path, "r") as f:
        cfg = tomllib.loads(f.attrs["config_toml"].decode() if isinstance(f.attrs["config_toml"], bytes) else f.attrs["config_toml"])
        beds = int(cfg["table"]["beds"])
        st = f["stats"]
        axes = [np.asarray(st[a]) for a in ("speed", "angle", "shields")]
        s = f["samples"]
        io = np.asarray(s["impact_offsets"])
        reb = np.asarray(s["rebounded"])
        rv = np.asarray(s["rebound_velocity"])
        eo = np.asarray(s["ejecta_offsets"])
        ev = np.asarray(s["ejecta_velocity"])
        ga = f["groups"].attrs["galileo_number"] if "groups" in f else math.nan
    na, nt = len(axes[1]), len(axes[2])

    def stats(i, j, k):
        c = (i * na + j) * nt + k
        a, b = int(io[c]), int(io[c + 1])
        v = axes[0][i]
        bed = np.arange(b - a) % beds
        sums = {name: ([0.0] * beds, [0.0] * beds) for name in NAMES}
        for r in range(b - a):
            n = a + r
            g = bed[r]
            sums["P_reb"][0][g] += reb[n]
            sums["P_reb"][1][g] += 1
            if reb[n]:
                vx, vz = rv[n]
                sums["e"][0][g] += math.hypot(vx, vz) / v
                sums["e"][1][g] += 1
                sums["theta_re"][0][g] += math.degrees(math.atan2(vz, vx))
                sums["theta_re"][1][g] += 1
            e0, e1 = int(eo[n]), int(eo[n + 1])
            sums["N_ej"][0][g] += e1 - e0
            sums["N_ej"][1][g] += 1
            for vx, vz in ev[e0:e1]:
                sums["v_ej"][0][g] += math.hypot(vx, vz)
                sums["v_ej"][1][g] += 1
        return {name: clustered(*sums[name]) for name in NAMES}

    return axes, stats, ga


def main(argv):
    ref_axes, ref_stats, _ = load(argv[1])
    zs = []
    print("| Ga | V [sqrt(gD)] | alpha [deg] | tau* | " + " | ".join(f"{n}: ref / this (z)" for n in NAMES) + " |")
    print("|---" * (4 + len(NAMES)) + "|")
    for other in argv[2:]:
        axes, stats, ga = load(other)
        for i, v in enumerate(axes[0]):
            for j, a in enumerate(axes[1]):
                for k, t in enumerate(axes[2]):
                    try:
                        ri = [int(np.flatnonzero(np.isclose(ax, x))[0]) for ax, x in zip(ref_axes, (v, a, t))]
                    except IndexError:
                        continue
                    sa, sb = ref_stats(*ri), stats(i, j, k)
                    cells = []
                    for name in NAMES:
                        (ma, ea), (mb, eb) = sa[name], sb[name]
                        se = math.hypot(ea, eb)
                        z = (mb - ma) / se if se > 0 and math.isfinite(se) else math.nan
                        if math.isfinite(z):
                            zs.append(z)
                            cells.append(f"{ma:.3g} / {mb:.3g} ({z:+.1f})")
                        elif math.isfinite(ma) or math.isfinite(mb):
                            cells.append(f"{ma:.3g} / {mb:.3g}")
                        else:
                            cells.append("-")
                    print(f"| {ga:.1f} | {v:g} | {a:g} | {t:g} | " + " | ".join(cells) + " |")
    zs = np.array(zs)
    print()
    print(f"{len(zs)} comparisons: largest |z| = {np.max(np.abs(zs)):.2f}, "
          f"{int(np.sum(np.abs(zs) > 2))} with |z| > 2, mean z = {zs.mean():+.2f}, "
          f"rms z = {math.sqrt(np.mean(zs ** 2)):.2f}")


if __name__ == "__main__":
    main(sys.argv)
