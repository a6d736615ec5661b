//! `aeolian bed`: prepare a settled bed and save it to HDF5.
//!
//! JSON keys: `grains`, `layers`, `packing_fraction`, `surface_height` (in
//! D above the bottom of the floor grains), `surface_roughness` (rms
//! deviation of the column tops from the surface, in D), `max_speed` (sqrt(gD)), `seconds`.

use clap::Args;
use serde_json::json;

use crate::Common;
use crate::config::Config;
use crate::provenance;

/// Where the bed goes without `--out`.
pub const DEFAULT_OUT: &str = "out/bed.h5";

#[derive(Debug, Clone, Args)]
pub struct BedArgs {
    /// Index of the bed (its random stream): beds 0, 1, ... are independent.
    #[arg(long, default_value_t = 0)]
    pub index: u64,
}

fn go<const D: usize>(cfg: &Config, common: &Common, args: &BedArgs) -> anyhow::Result<()> {
    let t = std::time::Instant::now();
    let mut rng = aeolian_core::rng::stream(cfg.seed, &[dem::bed::STREAM_BED, args.index]);
    let bed = dem::bed::prepare::<D>(&cfg.dem, &cfg.physics, &mut rng)?;
    let s = bed.summary(&cfg.physics);
    let out = common.out_or(DEFAULT_OUT);
    bed.save(&out, &provenance(cfg))?;
    let secs = t.elapsed().as_secs_f64();
    if common.json {
        super::print_json(&json!({
            "grains": s.grains,
            "layers": s.layers,
            "packing_fraction": s.packing_fraction,
            "surface_height": s.surface_height,
            "surface_roughness": s.surface_roughness,
            "max_speed": s.max_speed,
            "seconds": secs,
            "file": out.display().to_string(),
        }));
    } else {
        println!(
            "{D}D bed: {} grains in {:.2} layers, packing fraction {:.3}",
            s.grains, s.layers, s.packing_fraction
        );
        println!(
            "surface at {:.3} D (roughness {:.3} D rms), max speed {:.2e} sqrt(gD); {secs:.1} s",
            s.surface_height, s.surface_roughness, s.max_speed
        );
        println!("written to {}", out.display());
    }
    Ok(())
}

pub fn run(common: &Common, args: &BedArgs) -> anyhow::Result<()> {
    let cfg = common.load_config()?;
    crate::with_dimension!(cfg.dem.dimension, go(&cfg, common, args))
}
