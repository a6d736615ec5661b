//! `run.h5` writes NaN wherever a quantity is undefined (issue 23, finding
//! 15; the cases are listed in docs/hdf5.md, "Undefined values (NaN)"). On
//! main 9e55760, at a point without transport, `reptation_fraction` ("share
//! of Q in reptation") was 0.748, `mean_impact_speed` 0.214 m/s and
//! `replacement_residual` -0.66 (the residual "at the fixed point", which
//! does not exist there).

mod common;

use common::*;

/// Datasets of the transport group that are undefined without transport.
const UNDEFINED_AT_Q0: [&str; 10] = [
    "transport_rate_error",
    "transport_rate_abs_error",
    "mean_impact_speed",
    "mean_impact_angle",
    "replacement_residual",
    "reptation_fraction",
    "saltation_impact_speed",
    "saltation_impact_angle",
    "flux_decay_height",
    "flux_efold_height",
];

#[test]
fn quantities_without_meaning_at_q_zero_are_nan() {
    let sandbox = tempfile::tempdir().unwrap();
    let args = [
        "run",
        "--out",
        "r",
        "--set",
        "steady.splash=\"synthetic\"",
        "--set",
        "steady.samples=400",
        "--set",
        "steady.u_stars=[0.1, 0.5]",
    ];
    ok(&run_in(sandbox.path(), &args), "run");
    let f = hdf5::File::open(sandbox.path().join("r/run.h5")).unwrap();
    let g = f.group("transport").unwrap();
    let read = |name: &str| -> Vec<f64> { g.dataset(name).unwrap().read_raw().unwrap() };
    let q = read("transport_rate");
    assert!(
        q[0] == 0.0 && q[1] > 0.0,
        "Q = {q:?}: want no transport, then transport"
    );
    for name in UNDEFINED_AT_Q0 {
        let v = read(name);
        assert!(v[0].is_nan(), "{name} = {} at Q = 0", v[0]);
        assert!(v[1].is_finite(), "{name} = {} at Q > 0", v[1]);
    }
    // defined at both: the wind and the bed
    for name in ["shields_bed", "bed_fluid_stress", "liftoff_rate"] {
        assert!(read(name).iter().all(|x| x.is_finite()), "{name}");
    }
}
