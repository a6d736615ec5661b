//! What a splash-table impact costs, and what its statistics are, as the
//! levers of issue 8 change: the contact stiffness, the steps per contact,
//! and the time cap of an impact (`dem.impact.duration`).
//!
//! For each variant (a `[dem]` stiffness and steps per contact on top of
//! `configs/table_wide.toml`'s `[dem]`; only the config is read, its table
//! is no longer shipped), `--beds` beds are prepared (seed
//! 1, as the table build), a control run of each bed at every Shields number
//! lists the grains the wind alone ejects, and `--impacts` impacts per
//! condition are run with aim points from the stream `(7, condition,
//! impact)`, cycling over the beds. Every impact runs to the configured time
//! cap; as an impact is deterministic, its outcome under a shorter cap `T`
//! is the set of its lift-offs detected before `T`, so one run per impact
//! gives the statistics at every cap in `--caps`. The CPU time per impact at
//! cap `T` is the impact's thread CPU time scaled by its steps before `T`.
//!
//! Reported per variant, condition and cap, each with its standard error
//! over the impacts: rebound probability (binomial), restitution `|v_re|/V`
//! and rebound angle (over rebounds), ejecta per impact, mean ejecta speed
//! and angle (over ejecta), and the CPU seconds per impact.
//!
//! ```text
//! cargo run --release -p dem --example impact_cost_study -- \
//!     --impacts 100 --beds 4 --variants 4e7:32,4e6:32,4e7:20 --caps 0.5,1,2,4 \
//!     --conditions 3:12:0.02,5:12:0.02,20:12:0.02,80:12:0.02,20:40:0.02,20:12:0 \
//!     --json out/impact_cost_study.json
//! ```

#[path = "../benches/common/mod.rs"]
mod common;

use std::fmt::Write as _;

use aeolian_core::Physics;
use dem::experiments::impact::{ImpactOutcome, ImpactSpec, control_run, run_impact};
use rand::RngExt;
use rayon::prelude::*;

/// Stream tag of the study's aim points (independent of the table build's).
const STREAM_STUDY: u64 = 7;

struct Args {
    impacts: usize,
    beds: usize,
    variants: Vec<(f64, f64)>,
    caps: Vec<f64>,
    conditions: Vec<(f64, f64, f64)>,
    json: Option<String>,
}

fn list(s: &str) -> Vec<f64> {
    s.split(',')
        .map(|x| {
            x.trim()
                .parse()
                .unwrap_or_else(|_| panic!("not a number: {x}"))
        })
        .collect()
}

fn parse_args() -> Args {
    let mut a = Args {
        impacts: 100,
        beds: 4,
        variants: vec![(4e7, 32.0)],
        caps: vec![0.5, 1.0, 2.0, 4.0],
        conditions: vec![(20.0, 12.0, 0.02)],
        json: None,
    };
    let argv: Vec<String> = std::env::args().skip(1).collect();
    for w in argv.chunks(2) {
        let v = w.get(1).map(String::as_str).unwrap_or("");
        match w[0].as_str() {
            "--impacts" => a.impacts = v.parse().expect("--impacts N"),
            "--beds" => a.beds = v.parse().expect("--beds N"),
            "--caps" => a.caps = list(v),
            "--json" => a.json = Some(v.to_string()),
            "--variants" => {
                a.variants = v
                    .split(',')
                    .map(|x| {
                        let f = list(&x.replace(':', ","));
                        (f[0], f[1])
                    })
                    .collect()
            }
            "--conditions" => {
                a.conditions = v
                    .split(',')
                    .map(|x| {
                        let f = list(&x.replace(':', ","));
                        (f[0], f[1], f[2])
                    })
                    .collect()
            }
            o => panic!("unknown option {o}"),
        }
    }
    a
}

/// One impact's outcome and cost.
struct Run {
    out: ImpactOutcome<2>,
    cpu: f64,
}

/// Mean and standard error of the mean.
fn mean_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    if x.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = x.iter().sum::<f64>() / n;
    if x.len() < 2 {
        return (m, f64::NAN);
    }
    let var = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// Statistics of `runs` at cap `cap` [s of simulated time].
fn stats(runs: &[Run], speed: f64, cap: f64, s: f64) -> serde_json::Value {
    let n = runs.len() as f64;
    let (mut e, mut th, mut nej, mut vej, mut aej, mut cpu) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    let mut rebounds = 0usize;
    let mut capped = 0usize;
    for r in runs {
        if let Some(rb) = r.out.rebound.as_ref().filter(|l| l.time < cap) {
            rebounds += 1;
            e.push(rb.velocity.norm() / s / speed);
            th.push(rb.velocity[1].atan2(rb.velocity[0]).to_degrees());
        }
        let ej: Vec<_> = r
            .out
            .ejecta
            .iter()
            .filter(|l| l.time < cap && !l.wind_mobilized)
            .collect();
        nej.push(ej.len() as f64);
        for l in ej {
            vej.push(l.velocity.norm() / s);
            aej.push(l.velocity[1].atan2(l.velocity[0]).to_degrees());
        }
        let frac = (cap / r.out.duration).min(1.0);
        cpu.push(r.cpu * frac);
        if r.out.duration > cap {
            capped += 1;
        }
    }
    let p = rebounds as f64 / n;
    let pack = |(m, se): (f64, f64)| serde_json::json!([m, se]);
    serde_json::json!({
        "p_reb": [p, (p * (1.0 - p) / n).sqrt()],
        "restitution": pack(mean_se(&e)),
        "rebound_angle": pack(mean_se(&th)),
        "ejecta": pack(mean_se(&nej)),
        "ejecta_speed": pack(mean_se(&vej)),
        "ejecta_angle": pack(mean_se(&aej)),
        "cpu_per_impact": pack(mean_se(&cpu)),
        "reach_cap": capped as f64 / n,
    })
}

fn fmt(v: &serde_json::Value, k: &str, prec: usize) -> String {
    let m = v[k][0].as_f64().unwrap_or(f64::NAN);
    let se = v[k][1].as_f64().unwrap_or(f64::NAN);
    format!("{m:.prec$}({se:.prec$})")
}

fn main() {
    let a = parse_args();
    let p = Physics::default();
    let ts = p.time_scale();
    let s = p.speed_scale();
    let mut report = serde_json::Map::new();
    let mut md = String::new();
    for &(stiffness, spc) in &a.variants {
        let mut cfg = common::wide_table_config();
        cfg.stiffness = stiffness;
        cfg.steps_per_contact = spc;
        cfg.impact.duration = a.caps.iter().cloned().fold(0.0, f64::max);
        cfg.validate(&p).expect("valid variant");
        let t = std::time::Instant::now();
        let beds = dem::bed::prepare_many::<2>(&cfg, &p, 1, a.beds).expect("beds");
        let mut shields: Vec<f64> = a.conditions.iter().map(|c| c.2).collect();
        shields.sort_by(f64::total_cmp);
        shields.dedup();
        let controls: Vec<Vec<Vec<usize>>> = shields
            .iter()
            .map(|&sh| {
                beds.par_iter()
                    .map(|b| {
                        if sh > 0.0 {
                            control_run(b, sh, &cfg, &p).expect("control")
                        } else {
                            vec![]
                        }
                    })
                    .collect()
            })
            .collect();
        eprintln!(
            "variant k_n = {stiffness:e}, {spc} steps/contact: {} beds + controls in {:.1} s",
            a.beds,
            t.elapsed().as_secs_f64()
        );
        let jobs: Vec<(usize, usize)> = (0..a.conditions.len())
            .flat_map(|c| (0..a.impacts).map(move |i| (c, i)))
            .collect();
        let runs: Vec<Run> = jobs
            .par_iter()
            .map(|&(c, i)| {
                let (speed, angle, sh) = a.conditions[c];
                let mut rng = aeolian_core::rng::stream(1, &[STREAM_STUDY, c as u64, i as u64]);
                let spec = ImpactSpec {
                    speed,
                    angle,
                    shields: sh,
                    aim_x: rng.random::<f64>(),
                    aim_y: 0.5,
                };
                let b = i % a.beds;
                let k = shields
                    .iter()
                    .position(|&x| x == sh)
                    .expect("shields listed");
                let c0 = common::thread_cpu_time();
                let (out, _) = run_impact(&beds[b], &spec, &cfg, &p, Some(&controls[k][b]), None)
                    .expect("impact");
                Run {
                    out,
                    cpu: common::thread_cpu_time() - c0,
                }
            })
            .collect();
        let key = format!("k{stiffness:e}_spc{spc}");
        let mut vj = serde_json::Map::new();
        let _ = writeln!(
            md,
            "\n### k_n = {stiffness:e} m g'/D, {spc} steps per contact ({} beds, {} impacts per condition)\n",
            a.beds, a.impacts
        );
        let _ = writeln!(
            md,
            "| V | alpha | tau* | cap | P_reb | e | theta_re | N_ej | v_ej | theta_ej | CPU s/impact | at cap |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for (c, &(speed, angle, sh)) in a.conditions.iter().enumerate() {
            let rs = &runs[c * a.impacts..(c + 1) * a.impacts];
            let mut cj = serde_json::Map::new();
            for &cap in &a.caps {
                let st = stats(rs, speed, cap * ts, s);
                let _ = writeln!(
                    md,
                    "| {speed} | {angle} | {sh} | {cap} | {} | {} | {} | {} | {} | {} | {} | {:.2} |",
                    fmt(&st, "p_reb", 2),
                    fmt(&st, "restitution", 3),
                    fmt(&st, "rebound_angle", 1),
                    fmt(&st, "ejecta", 2),
                    fmt(&st, "ejecta_speed", 2),
                    fmt(&st, "ejecta_angle", 1),
                    fmt(&st, "cpu_per_impact", 2),
                    st["reach_cap"].as_f64().unwrap_or(f64::NAN),
                );
                cj.insert(format!("cap{cap}"), st);
            }
            vj.insert(
                format!("V{speed}_a{angle}_s{sh}"),
                serde_json::Value::Object(cj),
            );
        }
        report.insert(key, serde_json::Value::Object(vj));
        eprintln!("  done in {:.1} s", t.elapsed().as_secs_f64());
        print!("{md}");
        md.clear();
        if let Some(path) = &a.json {
            std::fs::write(path, serde_json::to_string_pretty(&report).expect("json"))
                .expect("write json");
        }
    }
}
