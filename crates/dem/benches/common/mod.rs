//! Shared set-up of the DEM step benchmark (`benches/step.rs`) and of the
//! LAMMPS comparison (`examples/bench_bed2d.rs`): a settled bed with an
//! impactor on its way in.

#![allow(dead_code)]

use aeolian_core::Physics;
use dem::DemConfig;
use dem::bed::{self, Bed};
use dem::config::BedConfig;
use dem::experiments::impact::sim_from_bed;
use dem::setup::{RunParams, run_params, wind};
use dem::sim::Sim;
use dem::space::{Vect, up};

/// The LAMMPS reference bed in 2D: 1000 mobile disks (20 layers on a
/// bed 50 D long) on a rough floor of 50 fixed grains, `k_n = 2e8 m g / D`,
/// `k_t = 2/7 k_n`, `mu = 0.5`, `dt = t_c / 32`, skin 0.1 D; binary
/// restitution pinned at 0.8 (the dashpot and `t_c` in `bench/lammps/in.bed2d`
/// follow from it). Everything else (the shielding radius, which sets our
/// cell size) is the default config's.
pub fn lammps_config(p: &Physics) -> DemConfig {
    let d = DemConfig::default();
    DemConfig {
        restitution: 0.8,
        // the config's stiffness is in m g' / D; the reference's in m g / D
        stiffness: 2e8 * p.gravity / p.reduced_gravity(),
        tangential_stiffness_ratio: 2.0 / 7.0,
        friction: 0.5,
        steps_per_contact: 32.0,
        skin: 0.1,
        bed: BedConfig {
            width: 50.0,
            layers: 20,
            ..d.bed.clone()
        },
        ..d
    }
}

/// The `[dem]` section of `configs/table_wide.toml` (the wide table's DEM:
/// `k_n = 4e6 m g'/D`, impacts ending 2 sqrt(D/g) after the release).
pub fn wide_table_config() -> DemConfig {
    let text = include_str!("../../../../configs/table_wide.toml");
    let doc: toml::Table = toml::from_str(text).expect("configs/table_wide.toml");
    doc.get("dem")
        .cloned()
        .map(|d| d.try_into().expect("[dem] of configs/table_wide.toml"))
        .unwrap_or_default()
}

/// A 3D bed of about 5000 mobile grains (8 layers on 25 D x 25 D) at the
/// default contact law.
pub fn config_3d() -> DemConfig {
    let d = DemConfig::default();
    DemConfig {
        dimension: 3,
        bed: BedConfig {
            width: 25.0,
            span: 25.0,
            layers: 8,
            ..d.bed.clone()
        },
        ..d
    }
}

/// Prepare a bed with `dem::bed::prepare` from the stream `(seed, 0xBE4C)`,
/// accepting a bed at rest to `settle_speed` sqrt(gD) (looser than the
/// production 1e-3: the benchmark needs a dense, quiet packing, not a
/// perfectly static one).
///
/// The bed is cached as `aeolian-bench-<name>.h5` in the system temp
/// directory (a bed takes tens of seconds to settle); delete the file to
/// re-prepare it.
pub fn prepare_bed<const D: usize>(cfg: &DemConfig, p: &Physics, seed: u64, name: &str) -> Bed<D> {
    let path = std::env::temp_dir().join(format!("aeolian-bench-{name}.h5"));
    if let Ok(b) = Bed::<D>::load(&path) {
        return b;
    }
    let mut c = cfg.clone();
    c.bed.settle_speed = 2e-2;
    let mut rng = aeolian_core::rng::stream(seed, &[0xBE4C]);
    let b = bed::prepare::<D>(&c, p, &mut rng).expect("bed preparation");
    let prov = aeolian_core::output::Provenance::new(
        format!("{c:?}"),
        env!("CARGO_PKG_VERSION"),
        "bench",
        seed,
    );
    if let Err(e) = b.save(&path, &prov) {
        eprintln!("could not cache the bed at {}: {e}", path.display());
    }
    b
}

/// The bed as a run with an impactor released `1.5 D` above the surface at
/// `speed` sqrt(gD), `angle` degrees below horizontal, aimed at the middle
/// of the bed (as `experiments::impact` places it, backed off along its path
/// until clear of every grain). `shields = None`: still fluid without any
/// fluid force (as in LAMMPS); `Some(tau)`: the impact experiment's wind.
/// Returns the run, its parameters and the impactor's index.
pub fn impact_sim<const D: usize>(
    bed: &Bed<D>,
    cfg: &DemConfig,
    p: &Physics,
    speed: f64,
    angle: f64,
    shields: Option<f64>,
) -> (Sim<D>, RunParams, usize) {
    let rp = run_params(cfg, p).expect("run parameters");
    let mut sim = sim_from_bed(bed, cfg, p, &rp, false);
    sim.set_wind(shields.map(|s| wind(cfg, p, s, bed.surface)));
    let zk = up::<D>();
    let d = p.diameter;
    let a = angle.to_radians();
    let mut dir = Vect::<D>::zeros();
    dir[0] = a.cos();
    dir[zk] = -a.sin();
    let mut aim = Vect::<D>::zeros();
    aim[0] = 0.5 * bed.period[0];
    if D == 3 {
        aim[1] = 0.5 * bed.period[1];
    }
    aim[zk] = bed.surface;
    let mut start = aim - dir * (1.5 * d / a.sin());
    let clear = |x: &Vect<D>| {
        (0..sim.len()).all(|j| {
            let mut dx = x - sim.pos(j);
            for ax in 0..D - 1 {
                let l = bed.period[ax];
                dx[ax] -= (dx[ax] / l).round() * l;
            }
            dx.norm() > 0.5 * d + sim.radius(j) + 0.01 * d
        })
    };
    let mut guard = 0;
    while !clear(&start) && guard < 400 {
        start -= dir * (0.05 * d);
        guard += 1;
    }
    let imp = sim.add_grain(
        start,
        0.5 * d,
        p.grain_density,
        p.added_mass_factor(),
        false,
    );
    sim.set_vel(imp, dir * (speed * p.speed_scale()));
    sim.init_forces();
    (sim, rp, imp)
}

/// Number of mobile grains of a run.
pub fn mobile_count<const D: usize>(sim: &Sim<D>) -> usize {
    (0..sim.len()).filter(|&i| sim.mobile(i)).count()
}

/// FNV-1a hash of the bits of every position, velocity and spin: equal
/// hashes = bit-identical runs.
pub fn hash_state<const D: usize>(sim: &Sim<D>) -> u64 {
    // FNV-1a over the bits of every position, velocity and spin (-0 and +0
    // count as equal: the 2D path leaves never-used zero components alone)
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: f64| {
        for b in (x + 0.0).to_bits().to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for i in 0..sim.len() {
        sim.pos(i).iter().for_each(|&x| eat(x));
        sim.vel(i).iter().for_each(|&x| eat(x));
        sim.spin(i).iter().for_each(|&x| eat(x));
    }
    h
}

/// CPU time of this thread \[s\] from `/proc/thread-self/schedstat` (ns
/// resolution; immune to time-sharing with other processes, unlike wall
/// time), or NaN where unavailable.
pub fn thread_cpu_time() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

/// The LAMMPS `gran/hooke/history` coefficients, time step and gravity of
/// a run in LAMMPS's units `m = D = g = 1`: `F_n = k_n delta - m_eff
/// gamma_n v_n` with `m_eff = m/2`, `F_t` likewise with `gamma_t`.
pub fn lammps_coefficients(rp: &RunParams, p: &Physics) -> String {
    let m = p.grain_mass();
    let (fk, fg) = (p.diameter / (m * p.gravity), p.time_scale() / (0.5 * m));
    format!(
        "LAMMPS: pair_coeff * * {:.6e} {:.6e} {:.6e} {:.6e} {} 1; timestep {:.6e}; gravity {:.8}",
        rp.law.kn * fk,
        rp.law.kt * fk,
        rp.law.gamma_n * fg,
        rp.law.gamma_t * fg,
        rp.law.mu,
        rp.dt / p.time_scale(),
        p.reduced_gravity() / p.gravity
    )
}
