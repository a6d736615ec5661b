"""Every kind of HDF5 output of the `aeolian` binary opens in xarray
(engine "h5netcdf", with `group=` for groups) with named dimensions,
coordinates and `units`, and in h5py with the `format`, `format_version` and
provenance attributes; and examples/python/plot_outputs.py runs on them.
The same holds for every shipped splash table in data/ (which must also
carry the fitted law `/fit` and the groups `/groups` it was built at), and
the example runs on the shipped default table.

    python tests/python/check_outputs.py PATH/TO/aeolian

Run by .ci/run from a pip-installed virtual environment. Prints one line per
check and a closing `N passed, N failed`; exits non-zero on a failure.
"""

import subprocess
import sys
import tempfile
import traceback
from pathlib import Path

import h5py
import xarray as xr

ROOT = Path(__file__).resolve().parents[2]
TINY_BED = [
    "--set", "dem.bed.width=10",
    "--set", "dem.bed.layers=2",
    "--set", "dem.impact.duration=0.5",
]
SWEEP = ["--set", "steady.u_stars=[0.3, 0.4]", "--set", "steady.samples=200"]


def run(binary, *args):
    subprocess.run([binary, *args], check=True, cwd=ROOT, stdout=subprocess.DEVNULL)


def make_outputs(binary, d):
    """The outputs, each made as small and fast as the command allows."""
    out = {}
    run(binary, "run", *SWEEP, "--out", str(d / "run"))
    out["run"] = d / "run" / "run.h5"
    run(binary, "shields", "--frozen", "0", "--speeds", "20", *SWEEP, "--out", str(d / "shields"))
    out["shields"] = d / "shields" / "shields.h5"
    run(
        binary, "table", "--config", "configs/table_test.toml",
        "--set", "table.speeds=[20.0, 60.0]", "--set", "table.shields=[0.0]",
        "--set", "table.realizations=1", "--set", "table.beds=1",
        "--set", "table.control_runs=false", *TINY_BED,
        "--out", str(d / "table.h5"),
    )
    out["table"] = d / "table.h5"
    run(binary, "bed", *TINY_BED, "--out", str(d / "bed.h5"))
    out["bed"] = d / "bed.h5"
    run(
        binary, "mobility", *TINY_BED, "--set", "dem.mobility.shields=[0.0, 0.1]",
        "--set", "dem.mobility.duration=1.0", "--set", "dem.mobility.beds=2",
        "--out", str(d / "mobility.h5"),
    )
    out["mobility"] = d / "mobility.h5"
    run(binary, "impact", "--speed", "20", "--angle", "10", *TINY_BED,
        "--trace", "0.05", "--out", str(d / "trace.h5"))
    out["trace"] = d / "trace.h5"
    run(binary, "hop", "--u-star", "0.4", "--speed", "1", "--angle", "40", "--out", str(d / "hop.h5"))
    out["hop"] = d / "hop.h5"
    run(binary, "hop", "--u-star", "0.4", "--speed", "1", "--angle", "40",
        "--ensemble", "20", "--out", str(d / "hops.h5"))
    out["hops"] = d / "hops.h5"
    run(binary, "seed-figures", "--quick", "--config", "configs/seed_paper.toml",
        "--out", str(d / "seed_figures.h5"))
    out["seed_figures"] = d / "seed_figures.h5"
    return out


def check_xarray(path, group, dims, coords, var):
    """`group` of `path` has `dims`, coordinate values with units for each
    of `coords`, and `var` over named dimensions with units."""
    ds = xr.open_dataset(path, engine="h5netcdf", group=group)
    for d in dims:
        assert d in ds.dims, f"{path.name}:{group}: no dimension {d}: {dict(ds.sizes)}"
    for c in coords:
        assert c in ds.coords, f"{path.name}:{group}: no coordinate {c}: {list(ds.coords)}"
        assert ds[c].attrs.get("units"), f"{c} has no units"
    v = ds[var]
    assert not any(d.startswith("phony_dim") for d in v.dims), v.dims
    assert v.attrs.get("units") is not None, f"{var} has no units"
    ds.close()


def check_shipped(path):
    """A shipped table also carries its fitted law and its groups."""
    with h5py.File(path, "r") as f:
        assert "fit" in f, f"{path.name}: no /fit (aeolian table fit --in-place)"
        assert len(f["fit"].keys()) + len(f["fit"].attrs) > 0, f"{path.name}: /fit is empty"
        assert "groups" in f, f"{path.name}: no /groups"
        for key in ("density_ratio", "galileo_number", "dimension"):
            assert key in f["groups"].attrs, f"{path.name}: /groups has no {key}"


SHIPPED = sorted((ROOT / "data").glob("*.h5"))


def check_h5py(path, fmt):
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == fmt, (f.attrs["format"], fmt)
        assert int(f.attrs["format_version"]) >= 1
        for key in ("config_toml", "crate_version", "git_commit", "created", "seed"):
            assert key in f.attrs, f"{path.name}: no provenance attribute {key}"


CHECKS = {
    "run": [
        ("h5py", "aeolian transport run"),
        ("xarray", "transport", ["u_star"], ["u_star"], "transport_rate"),
        ("xarray", "transport/profiles", ["u_star", "z", "z_edge"], ["u_star", "z", "z_edge"], "mass_flux"),
    ],
    "shields": [
        ("h5py", "aeolian shields study"),
        ("xarray", "variant_0", ["u_star"], ["u_star"], "transport_rate"),
        ("xarray", "splash_vs_shields", ["speed", "shields"], ["speed", "shields"], "replacement"),
    ],
    "table": [
        ("h5py", "aeolian splash table"),
        ("xarray", "stats", ["speed", "angle", "shields"], ["speed", "angle", "shields"], "rebound_probability"),
        ("xarray", "stats", ["ejecta_count"], ["ejecta_count"], "ejecta_histogram"),
        ("xarray", "samples", ["impact", "component"], [], "rebound_velocity"),
    ],
    "bed": [("h5py", "aeolian bed"), ("xarray", None, ["grain", "axis"], [], "position")],
    "mobility": [("h5py", "aeolian bed mobility"), ("xarray", None, ["shields", "bed"], ["shields"], "moved")],
    "trace": [("h5py", "aeolian impact trace"), ("xarray", None, ["time", "grain"], ["time", "traced_grain"], "contact_force")],
    "hop": [("h5py", "aeolian trajectory"), ("xarray", None, ["t"], ["t"], "x")],
    "hops": [("h5py", "aeolian hop ensemble"), ("xarray", None, ["hop"], [], "length")],
    "seed_figures": [
        ("h5py", "aeolian seed figures"),
        ("xarray", None, ["bed"], [], "bed_surface"),
        ("xarray", "mobility", ["shields", "bed"], ["shields"], "probability_per_bed"),
        ("xarray", "grid", ["angle", "speed_over_u_star", "shields"], ["angle", "speed_over_u_star", "shields"], "ejecta_mean"),
        ("xarray", "ejecta", ["ejectum", "component"], [], "velocity"),
        ("xarray", "impacts", ["impact", "component"], [], "rebound_velocity"),
        ("xarray", "fig2/panel_a_0", ["time", "grain", "axis"], ["time"], "position"),
        ("xarray", "fig3", ["time", "traced"], ["time"], "contact_force"),
    ],
}


for _p in SHIPPED:
    CHECKS[_p.name] = CHECKS["table"] + [("shipped",)]


def main(argv):
    binary = str(Path(argv[1]).resolve())
    passed = failed = 0
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        outputs = make_outputs(binary, d)
        outputs.update({p.name: p for p in SHIPPED})
        assert "splash_table.h5" in outputs, "no shipped default table data/splash_table.h5"
        tests = [(k, c) for k, cs in CHECKS.items() for c in cs]
        tests.append(("example", ("example", "table")))
        tests.append(("example", ("example", "splash_table.h5")))
        for kind, check in tests:
            name = f"{kind}: {check[0]} {check[1] if len(check) > 1 else ''}"
            try:
                if check[0] == "h5py":
                    check_h5py(outputs[kind], check[1])
                elif check[0] == "xarray":
                    check_xarray(outputs[kind], *check[1:])
                elif check[0] == "shipped":
                    check_shipped(outputs[kind])
                else:
                    plots = d / "plots" / check[1]
                    plots.mkdir(parents=True)
                    subprocess.run(
                        [sys.executable, str(ROOT / "examples/python/plot_outputs.py"),
                         str(outputs["run"]), str(outputs[check[1]]), str(plots)],
                        check=True, stdout=subprocess.DEVNULL,
                    )
                    for png in ("transport_rate.png", "splash_table.png"):
                        assert (plots / png).stat().st_size > 0, png
                print(f"ok   {name}")
                passed += 1
            except Exception:
                print(f"FAIL {name}")
                traceback.print_exc()
                failed += 1
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
