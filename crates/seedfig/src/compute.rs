//! The runs behind the figures: beds and control runs, the mobility sweep
//! (fig. 1), the impact grid (figs. 4-7), the traced impacts (figs. 2-3),
//! as independent jobs of one rayon pool, gathered in job order.

use anyhow::Context;
use dem::experiments::impact::{ImpactOutcome, ImpactSpec, run_impact};
use dem::experiments::mobility::{Mobility, critical_shields, mobility};
use rand::RngExt;
use rayon::prelude::*;
use splash::build::{Beds, Progress, STREAM_IMPACT, realization, to_record};
use splash::{CellStats, ImpactRecord};

use crate::{
    CellResult, FIG2_PANELS, ForceTrace, Grid, Inputs, PDF_ANGLE, PDF_COMPARE_SHIELDS, PDF_SHIELDS,
    PdfSet, Plan, Results, TRACE_CELL_BASE, Traced, analysis, nearest,
};

enum Job {
    Forces,
    Mobility { s: usize, b: usize },
    Impact { cell: usize, r: usize },
    Trace { panel: usize, r: usize },
}

enum JobOut<const D: usize> {
    Forces(Box<ForceTrace>),
    Mobility(Mobility),
    Impact(Box<ImpactOutcome<D>>, ImpactRecord),
    Trace(Box<Traced<D>>),
}

/// The control list of bed `b` at `shields`, if it was computed.
fn control_of<const D: usize>(beds: &Beds<D>, shields: f64, b: usize) -> Option<&[usize]> {
    beds.shields
        .iter()
        .position(|&s| s.to_bits() == shields.to_bits())
        .map(|k| beds.controls[k][b].as_slice())
}

/// Shields numbers nearest PDF_SHIELDS and PDF_COMPARE_SHIELDS (deduplicated),
/// and the angle nearest PDF_ANGLE, as grid indices.
fn pdf_indices(g: &Grid) -> (Vec<usize>, usize) {
    let mut s = vec![nearest(&g.shields, PDF_SHIELDS)];
    let c = nearest(&g.shields, PDF_COMPARE_SHIELDS);
    if c != s[0] {
        s.push(c);
    }
    (s, nearest(&g.angles, PDF_ANGLE))
}

/// Run everything `plan` asks for on `inputs` (dimension `D` of the DEM),
/// reporting to `progress` (`start` with the number of jobs, `cell_done` per
/// finished job).
pub fn compute<const D: usize>(
    inputs: &Inputs<'_>,
    plan: &Plan,
    progress: &dyn Progress,
) -> anyhow::Result<Results<D>> {
    plan.validate()?;
    let p = inputs.physics;
    let g = &plan.grid;
    let cfg = inputs;
    let mob = &cfg.dem.mobility;
    let n_beds = plan.beds.max(mob.beds);
    let u_ratio = |tau: f64| p.u_star_of_shields(tau) / p.speed_scale();
    // Shields numbers that need control runs: the grid's and fig. 2's
    let mut control_shields: Vec<f64> = g.shields.clone();
    control_shields.extend(FIG2_PANELS.iter().map(|c| c.2));
    control_shields.sort_by(f64::total_cmp);
    control_shields.dedup_by(|a, b| a.to_bits() == b.to_bits());
    progress.stage(&format!("{n_beds} beds + control runs"));
    let beds = Beds::<D>::prepare(
        cfg.dem,
        p,
        cfg.seed,
        n_beds,
        &control_shields,
        cfg.dem.impact.control,
    )
    .context("preparing beds and control runs")?;
    // the job list
    let (pdf_s, pdf_a) = pdf_indices(g);
    let reals = |cell: usize| {
        let (a, _, s) = g.index(cell);
        if a == pdf_a && pdf_s.contains(&s) {
            plan.pdf_realizations
        } else {
            plan.realizations
        }
    };
    let mut jobs = vec![Job::Forces];
    for panel in 0..FIG2_PANELS.len() {
        for r in 0..plan.trace_realizations {
            jobs.push(Job::Trace { panel, r });
        }
    }
    for s in 0..mob.shields.len() {
        for b in 0..mob.beds {
            jobs.push(Job::Mobility { s, b });
        }
    }
    for cell in 0..g.len() {
        for r in 0..reals(cell) {
            jobs.push(Job::Impact { cell, r });
        }
    }
    progress.start(jobs.len(), 0);
    progress.stage("seed figures");
    let outs = jobs
        .par_iter()
        .enumerate()
        .map(|(k, job)| -> anyhow::Result<JobOut<D>> {
            let out = match *job {
                Job::Mobility { s, b } => JobOut::Mobility(
                    mobility(&beds.beds[b], mob.shields[s], cfg.dem, p)
                        .with_context(|| format!("mobility: bed {b}, tau* = {}", mob.shields[s]))?,
                ),
                Job::Impact { cell, r } => {
                    let (a, v, s) = g.index(cell);
                    let tau = g.shields[s];
                    let speed = g.speeds[v] * u_ratio(tau);
                    let (o, rec) = realization(
                        &beds,
                        cfg.dem,
                        p,
                        cfg.seed,
                        cell,
                        r,
                        speed,
                        g.angles[a],
                        tau,
                    )
                    .with_context(|| {
                        format!(
                            "impact {r} at alpha {} deg, V/u* {}, tau* {tau}",
                            g.angles[a], g.speeds[v]
                        )
                    })?;
                    JobOut::Impact(Box::new(o), rec)
                }
                Job::Trace { panel, r } => {
                    JobOut::Trace(Box::new(traced(&beds, cfg, plan, panel, r)?))
                }
                Job::Forces => JobOut::Forces(Box::new(forces(&beds, cfg, plan)?)),
            };
            progress.cell_done(k);
            Ok(out)
        })
        .collect::<anyhow::Result<Vec<_>>>()?;

    // gather, in job order (deterministic)
    let ns_m = mob.shields.len();
    let mut mob_runs: Vec<Vec<Mobility>> = vec![vec![]; ns_m];
    let mut per_cell: Vec<Vec<(ImpactOutcome<D>, ImpactRecord)>> = vec![vec![]; g.len()];
    let mut traced_runs = vec![];
    let mut force_trace = None;
    let mut particle_steps = 0u64;
    for (job, out) in jobs.iter().zip(outs) {
        match (job, out) {
            (Job::Mobility { s, .. }, JobOut::Mobility(m)) => mob_runs[*s].push(m),
            (Job::Impact { cell, .. }, JobOut::Impact(o, rec)) => {
                particle_steps += o.particle_steps;
                per_cell[*cell].push((*o, rec));
            }
            (Job::Forces, JobOut::Forces(f)) => force_trace = Some(*f),
            (Job::Trace { .. }, JobOut::Trace(t)) => {
                particle_steps += t.outcome.particle_steps;
                traced_runs.push(*t);
            }
            _ => unreachable!("job and result kinds match"),
        }
    }
    let mob_mean: Vec<f64> = mob_runs
        .iter()
        .map(|runs| runs.iter().map(|m| m.probability).sum::<f64>() / runs.len().max(1) as f64)
        .collect();
    let critical = critical_shields(&mob.shields, &mob_mean);
    let cells: Vec<CellResult> = per_cell
        .into_iter()
        .enumerate()
        .map(|(cell, runs)| {
            let (_, v, s) = g.index(cell);
            let tau = g.shields[s];
            let ur = u_ratio(tau);
            let speed_gd = g.speeds[v] * ur;
            let records: Vec<ImpactRecord> = runs.iter().map(|(_, r)| r.clone()).collect();
            CellResult {
                u_ratio: ur,
                speed_gd,
                wind_mobilized: runs.iter().map(|(o, _)| to_record(o, p).1).sum(),
                came_to_rest: runs.iter().filter(|(o, _)| o.came_to_rest).count(),
                stats: CellStats::from_records(&records, speed_gd),
                records,
            }
        })
        .collect();
    let pdfs = pdf_s
        .iter()
        .map(|&s| pdf_set(g, &cells, s, pdf_a))
        .collect();
    Ok(Results {
        grid: g.clone(),
        cells,
        mob_shields: mob.shields.clone(),
        mob_runs,
        mob_mean,
        critical,
        traced: traced_runs,
        forces: force_trace,
        pdfs,
        grains: beds.beds[0].fixed.iter().filter(|f| !**f).count(),
        width: beds.beds[0].period[0] / p.diameter,
        beds: beds.beds,
        particle_steps,
    })
}

/// The spec of traced realization `r` of fig. 2 panel `panel`, its bed, and
/// the time its impactor's straight path takes from release until its lowest
/// point reaches the undisturbed surface, `t_hit = (h_release - D/2) / (V sin
/// alpha)` \[s\] (the first contact, give or take a protruding grain).
fn trace_spec<const D: usize>(
    beds: &Beds<D>,
    cfg: &Inputs<'_>,
    panel: usize,
    r: usize,
) -> (ImpactSpec, usize, f64) {
    let p = cfg.physics;
    let (angle, v_u, tau) = FIG2_PANELS[panel];
    let cell = TRACE_CELL_BASE + panel;
    let mut rng = aeolian_core::rng::stream(cfg.seed, &[STREAM_IMPACT, cell as u64, r as u64]);
    let spec = ImpactSpec {
        speed: v_u * p.u_star_of_shields(tau) / p.speed_scale(),
        angle,
        shields: tau,
        aim_x: rng.random::<f64>(),
        aim_y: rng.random::<f64>(),
    };
    // time from the start to the first contact (none with placement = "contact")
    let t_hit = match cfg.dem.impact.placement {
        dem::config::Placement::Release => {
            (cfg.dem.impact.release_height - 0.5) * p.diameter
                / (spec.speed * p.speed_scale() * angle.to_radians().sin())
        }
        dem::config::Placement::Contact => 0.0,
    };
    (spec, r % beds.beds.len(), t_hit)
}

/// Traced realization `r` of fig. 2 panel `panel`.
fn traced<const D: usize>(
    beds: &Beds<D>,
    cfg: &Inputs<'_>,
    plan: &Plan,
    panel: usize,
    r: usize,
) -> anyhow::Result<Traced<D>> {
    let p = cfg.physics;
    let (spec, b, t_hit) = trace_spec(beds, cfg, panel, r);
    let bed = &beds.beds[b];
    let (outcome, trace) = run_impact(
        bed,
        &spec,
        cfg.dem,
        p,
        control_of(beds, spec.shields, b),
        Some(plan.trace_interval),
    )
    .with_context(|| format!("traced impact {r} of fig. 2 panel {panel}"))?;
    let trace = trace.expect("a trace was requested");
    let dist = |threshold: f64, t_max: f64| {
        analysis::disturbance::<D>(
            &trace,
            &bed.fixed,
            bed.period[0],
            spec.aim_x * bed.period[0],
            bed.surface,
            p.diameter,
            threshold,
            t_max,
        )
    };
    let early = dist(
        analysis::DISTURBED_DISPLACEMENT,
        t_hit + analysis::EARLY_WINDOW * p.time_scale(),
    );
    let last = dist(analysis::POCKET_DISPLACEMENT, f64::INFINITY);
    Ok(Traced {
        panel,
        realization: r,
        bed: b,
        spec,
        outcome,
        trace,
        early,
        last,
        t_hit,
    })
}

/// Fig. 3: fig. 2 panel (a), realization 0, re-run (deterministically, the
/// same run) with fine snapshots and stopped `--force-window` after `t_hit`.
fn forces<const D: usize>(
    beds: &Beds<D>,
    cfg: &Inputs<'_>,
    plan: &Plan,
) -> anyhow::Result<ForceTrace> {
    let p = cfg.physics;
    let (spec, b, t_hit) = trace_spec(beds, cfg, 0, 0);
    let mut dem_cfg = cfg.dem.clone();
    dem_cfg.impact.duration = t_hit / p.time_scale() + plan.force_window;
    let (_, trace) = run_impact(
        &beds.beds[b],
        &spec,
        &dem_cfg,
        p,
        control_of(beds, spec.shields, b),
        Some(plan.force_interval),
    )
    .context("fig. 3 force trace")?;
    let mut trace = trace.expect("a trace was requested");
    // positions are not needed (fig. 2 has them): keep the file small
    trace.positions.clear();
    let ng = trace.grains.len();
    let last = trace.times.last().copied().unwrap_or(0.0);
    let outcome_ejecta = (0..ng)
        .filter_map(|c| {
            let k = (0..trace.times.len())
                .rev()
                .find(|&k| trace.force[k * ng + c] > 0.0)?;
            (trace.times[k] < last).then(|| (trace.grains[c], trace.times[k]))
        })
        .collect();
    Ok(ForceTrace {
        trace,
        t_hit,
        outcome_ejecta,
    })
}

/// Fig. 7's samples at grid Shields index `s` and angle index `a`.
fn pdf_set(g: &Grid, cells: &[CellResult], s: usize, a: usize) -> PdfSet {
    let mut set = PdfSet {
        shields: g.shields[s],
        angle: g.angles[a],
        ..PdfSet::default()
    };
    for v in 0..g.speeds.len() {
        let (sp, an) = cells[g.cell(a, v, s)].ejecta();
        set.speed_cv.push(
            analysis::mean_std(&sp)
                .map(|(m, sd)| sd / m)
                .unwrap_or(f64::NAN),
        );
        if let (Some(x), Some(y)) = (analysis::standardize(&sp), analysis::standardize(&an)) {
            set.speed.extend(x);
            set.angle_samples.extend(y);
        }
    }
    set.speed.sort_by(f64::total_cmp);
    set.angle_samples.sort_by(f64::total_cmp);
    set.ks_speed_exp = analysis::ks_distance(&set.speed, analysis::exponential_cdf);
    set.ks_speed_uniform = analysis::ks_distance(&set.speed, analysis::uniform_cdf);
    set.ks_angle_uniform = analysis::ks_distance(&set.angle_samples, analysis::uniform_cdf);
    set.ks_angle_exp = analysis::ks_distance(&set.angle_samples, analysis::exponential_cdf);
    set
}
