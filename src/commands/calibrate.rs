//! `aeolian calibrate`: the fixed-bed restitution calibration of the normal
//! dashpot (docs/model.md §1.7; the seed paper's choice of damping).
//!
//! One bed is prepared (bed 0 of the seed, as `aeolian bed --index 0`), held
//! still, and hit by `dem.calibrate.impacts` impacts at `dem.calibrate.speed`
//! and `dem.calibrate.angle` at evenly spaced points; bisection on the binary
//! restitution `dem.restitution` (which sets `gamma_n`) finds the value whose
//! mean fixed-bed restitution `|v_out| / |v_in|` is `dem.calibrate.target`
//! to within `dem.calibrate.tolerance`. Only the impactor moves, so the
//! calibration takes seconds.
//!
//! JSON keys: `damping` (the normal dashpot `gamma_n` \[N s/m\]),
//! `binary_restitution` (the `dem.restitution` to use),
//! `fixed_bed_restitution` (what it gives), plus `target`, `tolerance`,
//! `converged` (|fixed - target| <= tolerance), `iterations`, `seconds`,
//! `file`, `set` (the `--set` override line).
//!
//! `--out` (default `out/calibration.toml`) receives the TOML snippet
//! `[dem]\nrestitution = X`, a valid config file by itself (every other key
//! takes its default) and the text to paste into a config.

use clap::Args;
use serde_json::json;

use crate::Common;
use crate::config::Config;

#[derive(Debug, Clone, Args)]
pub struct CalibrateArgs {}

/// Where the snippet goes without `--out`.
pub const DEFAULT_OUT: &str = "out/calibration.toml";

/// The TOML snippet written at `--out`.
fn snippet(cfg: &Config, c: &dem::experiments::calibrate::Calibration) -> String {
    let k = &cfg.dem.calibrate;
    format!(
        "# aeolian calibrate: binary restitution whose fixed-bed restitution is {:.4}\n\
         # (target {} at V = {} sqrt(gD), alpha = {} deg, {} impacts, {}D, stiffness {:e});\n\
         # normal dashpot gamma_n = {:.6e} N s/m.\n\
         [dem]\nrestitution = {}\n",
        c.fixed_bed_restitution,
        k.target,
        k.speed,
        k.angle,
        k.impacts,
        cfg.dem.dimension,
        cfg.dem.stiffness,
        c.gamma_n,
        c.binary_restitution
    )
}

fn go<const D: usize>(cfg: &Config, common: &Common) -> anyhow::Result<()> {
    let t = std::time::Instant::now();
    let p = &cfg.physics;
    let mut rng = aeolian_core::rng::stream(cfg.seed, &[dem::bed::STREAM_BED, 0]);
    let bed = dem::bed::prepare::<D>(&cfg.dem, p, &mut rng)?;
    let c = dem::experiments::calibrate::calibrate::<D>(&bed, &cfg.dem, p)?;
    let k = &cfg.dem.calibrate;
    let converged = (c.fixed_bed_restitution - k.target).abs() <= k.tolerance;
    let out = common.out_or(DEFAULT_OUT);
    aeolian_core::output::write_text_atomically(&out, &snippet(cfg, &c))?;
    let set = format!("--set dem.restitution={}", c.binary_restitution);
    let secs = t.elapsed().as_secs_f64();
    if common.json {
        super::print_json(&json!({
            "damping": c.gamma_n,
            "binary_restitution": c.binary_restitution,
            "fixed_bed_restitution": c.fixed_bed_restitution,
            "target": k.target,
            "tolerance": k.tolerance,
            "converged": converged,
            "iterations": c.iterations,
            "seconds": secs,
            "file": out.display().to_string(),
            "set": set,
        }));
    } else {
        println!(
            "fixed-bed calibration ({D}D): V = {} sqrt(gD), alpha = {} deg, {} impacts",
            k.speed, k.angle, k.impacts
        );
        println!("  binary restitution     {:.6}", c.binary_restitution);
        println!(
            "  fixed-bed restitution  {:.4} (target {} +- {})",
            c.fixed_bed_restitution, k.target, k.tolerance
        );
        println!("  normal dashpot gamma_n {:.4e} N s/m", c.gamma_n);
        if !converged {
            println!(
                "  warning: the target is not reached within the tolerance (it lies outside what binary restitutions in [{}, 1] give)",
                dem::experiments::calibrate::MIN_BINARY_RESTITUTION
            );
        }
        println!("{set}");
        println!("written to {}; {secs:.1} s", out.display());
    }
    Ok(())
}

pub fn run(common: &Common, _args: &CalibrateArgs) -> anyhow::Result<()> {
    let cfg = common.load_config()?;
    crate::with_dimension!(cfg.dem.dimension, go(&cfg, common))
}
