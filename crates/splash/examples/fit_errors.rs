//! The fit's cell errors against a bootstrap over the impacts of each cell,
//! and each law's residuals by speed, angle and Shields number (a
//! diagnostic for docs/splash-validation.md, "The fitted splash law"):
//! `cargo run --release -p splash --example fit_errors -- TABLE [B]`.
//!
//! For every law and cell the standard error the fit weighted the cell
//! with (its last round, [`splash::fit::Residual`]) beside the bootstrap
//! standard error of the cell's statistic: `B` (default 400) resamples of
//! the cell's impacts with replacement, each impact with its rebound and
//! all its ejecta (so the bootstrap carries the correlation of the ejecta
//! of one impact and the statistic's own kurtosis). Printed per law: the
//! median and the pooled ratio `sqrt(sum sigma_boot^2 / sum sigma_fit^2)`,
//! `chi^2/dof` with the fit's and with the bootstrap errors, and per node
//! of each axis the mean `z^2`, the mean `z` and (variances) the mean
//! ratio cell / law.

use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;

use rand::RngExt;
use splash::fit::{QUANTITIES, fit_table_with_residuals};
use splash::{CellStats, SplashTable};

/// Statistics of fewer samples are left out of the comparison.
const MIN_SAMPLES: u64 = 8;

fn key(v: f64, a: f64, t: f64) -> (u64, u64, u64) {
    (v.to_bits(), a.to_bits(), t.to_bits())
}

fn main() {
    let mut args = std::env::args().skip(1);
    let path = PathBuf::from(args.next().expect("usage: fit_errors TABLE [B]"));
    let reps: usize = args.next().map_or(400, |b| b.parse().expect("B: a count"));
    // with a quantity's name: its cells one by one
    let detail = args.next();
    let table = SplashTable::read_hdf5(&path).unwrap();
    let (fit, residuals) = fit_table_with_residuals(&table).unwrap();
    let ax = table.axes();
    let index: HashMap<_, usize> = (0..ax.len())
        .map(|c| {
            let (v, a, t) = ax.node(c);
            (key(v, a, t), c)
        })
        .collect();
    // bootstrap moments per cell: reps x 11
    let boot: Vec<Vec<[f64; 11]>> = (0..ax.len())
        .map(|c| {
            let (v, _, _) = ax.node(c);
            let recs = table.samples().records(c);
            let n = recs.len();
            let mut r = aeolian_core::rng::stream(17, &[c as u64]);
            (0..reps)
                .map(|_| {
                    let pick: Vec<_> = (0..n)
                        .map(|_| recs[((r.random::<f64>() * n as f64) as usize).min(n - 1)].clone())
                        .collect();
                    splash::Moments::to_array(CellStats::from_records(&pick, v).moments())
                })
                .collect()
        })
        .collect();
    for (q, res) in QUANTITIES.into_iter().zip(&residuals) {
        let law = fit.law(q);
        let is_var = q.mean_of_variance().is_some();
        let (mut s_fit, mut s_boot, mut chi_fit, mut chi_boot, mut n_boot) =
            (0.0, 0.0, 0.0, 0.0, 0usize);
        let mut ratios = Vec::new();
        let mut by: BTreeMap<(char, i64), (f64, f64, f64, usize)> = BTreeMap::new();
        for r in res {
            let c = index[&key(r.x.speed, r.x.angle_deg, r.x.shields)];
            let vals: Vec<f64> = boot[c]
                .iter()
                .map(|m| m[q as usize])
                .filter(|x| x.is_finite())
                .collect();
            let z = r.z();
            for (k, node) in [
                ('V', (r.x.speed * 100.0).round() as i64),
                ('a', (r.x.angle_deg * 100.0).round() as i64),
                ('t', (r.x.shields * 1000.0).round() as i64),
            ] {
                let e = by.entry((k, node)).or_default();
                e.0 += z * z;
                e.1 += z;
                e.2 += r.cell / r.law;
                e.3 += 1;
            }
            // (a statistic of a few samples has a degenerate bootstrap)
            if r.floored || vals.len() < reps / 2 || q.count(&table.cells()[c]) < MIN_SAMPLES {
                continue;
            }
            let m = vals.iter().sum::<f64>() / vals.len() as f64;
            let sd = (vals.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (vals.len() - 1) as f64)
                .sqrt();
            if detail.as_deref() == Some(q.name()) {
                println!(
                    "   cell V {:7.2} a {:4.0} t {:.3} n {:5}: cell {:10.4} law {:10.4} sigma fit {:9.4} boot {:9.4} z {:6.2}",
                    r.x.speed,
                    r.x.angle_deg,
                    r.x.shields,
                    q.count(&table.cells()[c]),
                    r.cell,
                    r.law,
                    r.sigma,
                    sd,
                    z
                );
            }
            if sd > 0.0 {
                s_fit += r.sigma * r.sigma;
                s_boot += sd * sd;
                ratios.push(sd / r.sigma);
                chi_fit += z * z;
                chi_boot += ((r.cell - r.law) / sd).powi(2);
                n_boot += 1;
            }
        }
        ratios.sort_by(f64::total_cmp);
        let free = law.free.iter().filter(|&&f| f).count() as f64;
        let dof = n_boot as f64 - free;
        println!(
            "\n{:22} {:28} chi2/dof {:6.2} ({} dof) | {} cells with a bootstrap: sigma_boot/sigma_fit median {:.2}, pooled {:.2}; chi2/dof fit errors {:.2}, bootstrap errors {:.2}",
            q.name(),
            law.form.name(),
            law.chi2_per_dof,
            law.dof,
            n_boot,
            ratios.get(ratios.len() / 2).copied().unwrap_or(f64::NAN),
            (s_boot / s_fit).sqrt(),
            chi_fit / dof,
            chi_boot / dof,
        );
        println!("   params {:?} +- {:?}", law.params, law.errors());
        for ((k, node), (z2, z, ratio, n)) in &by {
            let div = if *k == 't' { 1000.0 } else { 100.0 };
            let n = *n as f64;
            print!(
                "   {k} {:7.2}: <z^2> {:6.2} <z> {:6.2} ({:3})",
                *node as f64 / div,
                z2 / n,
                z / n,
                n as usize
            );
            if is_var {
                print!(" <cell/law> {:.2}", ratio / n);
            }
            println!();
        }
    }
}
