//! The HDF5 file of `aeolian seed-figures` (layout in
//! docs/seed-reproduction.md).

use std::path::Path;

use aeolian_core::h5::{self, Dim};
use aeolian_core::output::{write_atomically, write_str_attr};

use aeolian_core::output::Provenance;

use crate::{FIG2_PANELS, Inputs, Results};

fn attr_f64(loc: &hdf5::Location, name: &str, v: f64) -> hdf5::Result<()> {
    loc.new_attr::<f64>().create(name)?.write_scalar(&v)
}

fn attr_u64(loc: &hdf5::Location, name: &str, v: u64) -> hdf5::Result<()> {
    loc.new_attr::<u64>().create(name)?.write_scalar(&v)
}

/// A variable over `dims` with `units`, through the one HDF5 writer
/// (`aeolian_core::h5`: dimension scales, no time stamps); the description
/// is its name.
fn var<T: hdf5::H5Type>(
    g: &hdf5::Group,
    name: &str,
    data: &[T],
    dims: &[&Dim],
    units: &str,
) -> hdf5::Result<()> {
    h5::variable(g, name, data, dims, units, name).map(|_| ())
}

/// Root attribute `format` of `seed_figures.h5`.
pub const SEED_FIGURES_FORMAT: &str = "aeolian seed figures";
/// Version of its layout (docs/seed-reproduction.md).
pub const SEED_FIGURES_FORMAT_VERSION: u32 = 1;

/// Write `r` (computed on `cfg` in `seconds`) with provenance `prov` to
/// `path`, atomically.
pub fn write<const D: usize>(
    path: &Path,
    cfg: &Inputs<'_>,
    prov: &Provenance,
    r: &Results<D>,
    seconds: f64,
) -> anyhow::Result<()> {
    let p = cfg.physics;
    write_atomically(path, |tmp| -> anyhow::Result<()> {
        let f = aeolian_core::h5::create(
            tmp,
            SEED_FIGURES_FORMAT,
            SEED_FIGURES_FORMAT_VERSION,
            Some(prov),
        )?;
        attr_u64(&f, "dimension", D as u64)?;
        attr_f64(&f, "critical_shields", r.critical.unwrap_or(f64::NAN))?;
        attr_u64(&f, "grains_per_bed", r.grains as u64)?;
        attr_u64(&f, "beds", r.beds.len() as u64)?;
        attr_f64(&f, "bed_width", r.width)?;
        attr_f64(&f, "seconds", seconds)?;
        attr_f64(&f, "particle_steps", r.particle_steps as f64)?;
        let surfaces: Vec<f64> = r.beds.iter().map(|b| b.surface / p.diameter).collect();
        let bed = h5::dimension(&f, "bed", surfaces.len())?;
        var(&f, "bed_surface", &surfaces, &[&bed], "D")?;

        // fig. 1
        let m = f.create_group("mobility")?;
        let ms = h5::coordinate(&m, "shields", &r.mob_shields, "1", "bed Shields number")?;
        let unit = if D == 2 {
            "1 / (sqrt(D/g) D)"
        } else {
            "1 / (sqrt(D/g) D^2)"
        };
        var(&m, "probability", &r.mob_mean, &[&ms], unit)?;
        let nb = r.mob_runs.first().map_or(0, |v| v.len());
        let mb = h5::dimension(&m, "bed", nb)?;
        let per_bed: Vec<f64> = r.mob_runs.iter().flatten().map(|x| x.probability).collect();
        var(&m, "probability_per_bed", &per_bed, &[&ms, &mb], unit)?;
        let moved: Vec<u64> = r
            .mob_runs
            .iter()
            .flatten()
            .map(|x| x.moved as u64)
            .collect();
        var(&m, "moved", &moved, &[&ms, &mb], "1")?;
        attr_f64(&m, "duration", cfg.dem.mobility.duration)?;
        attr_f64(&m, "displacement", cfg.dem.mobility.displacement)?;
        attr_f64(&m, "critical_shields", r.critical.unwrap_or(f64::NAN))?;

        // figs. 4-6: the grid
        let g = &r.grid;
        let gr = f.create_group("grid")?;
        let ga = h5::coordinate(
            &gr,
            "angle",
            &g.angles,
            "deg below horizontal",
            "impact angle",
        )?;
        let gv = h5::coordinate(
            &gr,
            "speed_over_u_star",
            &g.speeds,
            "u*",
            "impact speed over u*",
        )?;
        let gs = h5::coordinate(&gr, "shields", &g.shields, "1", "bed Shields number")?;
        let ur: Vec<f64> = g
            .shields
            .iter()
            .map(|&t| p.u_star_of_shields(t) / p.speed_scale())
            .collect();
        var(&gr, "u_star", &ur, &[&gs], "sqrt(g D)")?;
        let field = |name: &str, units: &str, v: &dyn Fn(&crate::CellResult) -> f64| {
            let data: Vec<f64> = r.cells.iter().map(v).collect();
            var(&gr, name, &data, &[&ga, &gv, &gs], units)
        };
        field("impact_speed", "sqrt(g D)", &|c| c.speed_gd)?;
        field("impacts", "1", &|c| c.stats.n_impacts as f64)?;
        field("rebound_probability", "1", &|c| c.stats.rebound_probability)?;
        field("restitution_mean", "1", &|c| c.stats.restitution_mean)?;
        field("restitution_var", "1", &|c| c.stats.restitution_var)?;
        field("rebound_angle_mean", "deg", &|c| c.stats.rebound_angle_mean)?;
        field("rebound_angle_var", "deg^2", &|c| c.stats.rebound_angle_var)?;
        field("ejecta_mean", "1", &|c| c.stats.ejecta_mean)?;
        field("ejecta_var", "1", &|c| c.stats.ejecta_var)?;
        field("ejection_speed_mean", "sqrt(g D)", &|c| {
            c.stats.ejection_speed_mean
        })?;
        field("ejection_speed_var", "g D", &|c| c.stats.ejection_speed_var)?;
        field("ejection_speed_mean_u", "u*", &|c| c.speed_mean_u())?;
        field("ejection_speed_var_u", "u*^2", &|c| c.speed_var_u())?;
        field("ejection_angle_mean", "deg above horizontal", &|c| {
            c.stats.ejection_angle_mean
        })?;
        field("ejection_angle_var", "deg^2", &|c| {
            c.stats.ejection_angle_var
        })?;
        field("wind_mobilized", "1", &|c| c.wind_mobilized as f64)?;
        field("came_to_rest", "1", &|c| c.came_to_rest as f64)?;
        // every ejectum and every impact, to recompute anything
        let (mut cell, mut real, mut vel): (Vec<u64>, Vec<u64>, Vec<f64>) =
            (vec![], vec![], vec![]);
        let (mut icell, mut ireal, mut nej, mut reb) = (vec![], vec![], vec![], vec![]);
        for (k, c) in r.cells.iter().enumerate() {
            for (i, rec) in c.records.iter().enumerate() {
                icell.push(k as u64);
                ireal.push(i as u64);
                nej.push(rec.ejecta.len() as u64);
                reb.extend(rec.rebound.unwrap_or([f64::NAN; 2]));
                for e in &rec.ejecta {
                    cell.push(k as u64);
                    real.push(i as u64);
                    vel.extend(e);
                }
            }
        }
        let ej = f.create_group("ejecta")?;
        write_str_attr(&ej, "cell", "grid cell (a * n_speeds + v) * n_shields + s")?;
        let en = h5::dimension(&ej, "ejectum", cell.len())?;
        let ec = h5::dimension(&ej, "component", 2)?;
        var(&ej, "cell", &cell, &[&en], "1")?;
        var(&ej, "realization", &real, &[&en], "1")?;
        var(&ej, "velocity", &vel, &[&en, &ec], "sqrt(g D), [vx, vz]")?;
        let im = f.create_group("impacts")?;
        let inn = h5::dimension(&im, "impact", icell.len())?;
        let ic = h5::dimension(&im, "component", 2)?;
        var(&im, "cell", &icell, &[&inn], "1")?;
        var(&im, "realization", &ireal, &[&inn], "1")?;
        var(&im, "ejecta", &nej, &[&inn], "1")?;
        var(
            &im,
            "rebound_velocity",
            &reb,
            &[&inn, &ic],
            "sqrt(g D), [vx, vz]; NaN: no rebound",
        )?;

        // figs. 2-3: traced impacts
        let f2 = f.create_group("fig2")?;
        for t in &r.traced {
            let (a, v, s) = FIG2_PANELS[t.panel];
            let name = format!("panel_{}_{}", (b'a' + t.panel as u8) as char, t.realization);
            let grp = f2.create_group(&name)?;
            attr_f64(&grp, "angle", a)?;
            attr_f64(&grp, "speed_over_u_star", v)?;
            attr_f64(&grp, "shields", s)?;
            attr_f64(&grp, "speed", t.spec.speed)?;
            attr_f64(&grp, "aim_x", t.spec.aim_x)?;
            attr_u64(&grp, "bed", t.bed as u64)?;
            attr_f64(&grp, "t_hit", t.t_hit)?;
            attr_u64(&grp, "early_disturbed_grains", t.early.moved as u64)?;
            attr_f64(&grp, "early_disturbed_width", t.early.width)?;
            attr_f64(&grp, "early_disturbed_depth", t.early.depth)?;
            attr_u64(&grp, "final_disturbed_grains", t.last.moved as u64)?;
            attr_f64(&grp, "final_disturbed_width", t.last.width)?;
            attr_f64(&grp, "final_disturbed_depth", t.last.depth)?;
            let ejected: Vec<u64> = t.outcome.ejecta.iter().map(|e| e.grain as u64).collect();
            let pe = h5::dimension(&grp, "ejectum", ejected.len())?;
            var(&grp, "ejected_grains", &ejected, &[&pe], "1")?;
            let times: Vec<f64> = t.outcome.ejecta.iter().map(|e| e.time).collect();
            var(&grp, "ejection_time", &times, &[&pe], "s")?;
            attr_f64(
                &grp,
                "rebound_time",
                t.outcome.rebound.map_or(f64::NAN, |x| x.time),
            )?;
            if t.realization != 0 {
                continue; // the trace itself only of the drawn realization
            }
            let tr = &t.trace;
            let pt = h5::coordinate(&grp, "time", &tr.times, "s", "time since release")?;
            let pg = h5::dimension(&grp, "grain", tr.n_grains)?;
            let pa = h5::dimension(&grp, "axis", D)?;
            var(&grp, "position", &tr.positions, &[&pt, &pg, &pa], "m")?;
            let gi: Vec<u64> = tr.grains.iter().map(|&x| x as u64).collect();
            let pk = h5::dimension(&grp, "traced", gi.len())?;
            var(&grp, "traced_grains", &gi, &[&pk], "1")?;
            var(&grp, "contact_force", &tr.force, &[&pt, &pk], "N")?;
            var(
                &grp,
                "contact_force_direction",
                &tr.direction,
                &[&pt, &pk],
                "deg from +x towards +z",
            )?;
        }

        // fig. 3: the fine force trace of panel (a), realization 0
        if let Some(ft) = &r.forces {
            let grp = f.create_group("fig3")?;
            let tr = &ft.trace;
            attr_f64(&grp, "t_hit", ft.t_hit)?;
            let ft_t = h5::coordinate(&grp, "time", &tr.times, "s", "time since release")?;
            let gi: Vec<u64> = tr.grains.iter().map(|&x| x as u64).collect();
            let fk = h5::dimension(&grp, "traced", gi.len())?;
            var(&grp, "traced_grains", &gi, &[&fk], "1")?;
            var(&grp, "contact_force", &tr.force, &[&ft_t, &fk], "N")?;
            var(
                &grp,
                "contact_force_direction",
                &tr.direction,
                &[&ft_t, &fk],
                "deg from +x towards +z",
            )?;
            attr_f64(
                &grp,
                "force_unit_m_g_prime",
                p.grain_mass() * p.reduced_gravity(),
            )?;
        }

        // fig. 7
        let f7 = f.create_group("fig7")?;
        for set in &r.pdfs {
            let grp = f7.create_group(&format!("shields_{}", set.shields))?;
            attr_f64(&grp, "shields", set.shields)?;
            attr_f64(&grp, "angle", set.angle)?;
            let sn = h5::dimension(&grp, "speed_sample", set.speed.len())?;
            let an = h5::dimension(&grp, "angle_sample", set.angle_samples.len())?;
            let cn = h5::dimension(&grp, "speed_node", set.speed_cv.len())?;
            var(&grp, "speed_standardized", &set.speed, &[&sn], "1")?;
            var(&grp, "angle_standardized", &set.angle_samples, &[&an], "1")?;
            var(&grp, "speed_cv", &set.speed_cv, &[&cn], "1")?;
            attr_f64(&grp, "ks_speed_exponential", set.ks_speed_exp)?;
            attr_f64(&grp, "ks_speed_uniform", set.ks_speed_uniform)?;
            attr_f64(&grp, "ks_angle_uniform", set.ks_angle_uniform)?;
            attr_f64(&grp, "ks_angle_exponential", set.ks_angle_exp)?;
        }
        Ok(())
    })
}
