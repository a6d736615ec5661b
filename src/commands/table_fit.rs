//! `aeolian table fit --table FILE (--out FILE | --in-place) [--plots
//! DIR]`: fit the smooth splash law across the cells of a splash table
//! ([`splash::fit_table`], forms and method in `splash::fit` and
//! docs/splash-validation.md, "The fitted splash law"), print every law with
//! its parameters, their standard errors and `chi^2/dof`, and store the fit
//! with the table (group `/fit`, docs/hdf5.md) in a new file at `--out`, or
//! with `--in-place` in the table file itself (rewritten atomically); the
//! table is never rewritten without `--in-place`. With `--plots DIR` the
//! fitted curves beside the table's cells (with standard errors) are written
//! there as SVG (`src/fit_plot.rs`).
//!
//! JSON keys: `table`, `file`, `plots` (directory or null), `laws` (one
//! object per statistic: `quantity`, `form`, `formula`, `citation`,
//! `parameters` (name -> value), `errors` (name -> standard error; 0 for a
//! fixed parameter), `fixed` (names of the parameters fixed at 0 because
//! the grid cannot determine them), `chi2_per_dof`, `dof`, `cells_used`,
//! `cells_skipped`).

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use serde_json::{Map, json};

use aeolian_core::input::same_file;

use super::finite_or;
use super::outputs::Outputs;
use crate::Common;

#[derive(Debug, Clone, Args)]
pub struct FitArgs {
    /// The splash table to fit (HDF5, docs/hdf5.md); it is read, and
    /// rewritten only with --in-place.
    #[arg(long)]
    pub table: PathBuf,
    /// Store the fit in --table itself (rewritten atomically) instead of a
    /// new file at --out.
    #[arg(long)]
    pub in_place: bool,
    /// Write plots of the fitted laws beside the table's cells to this directory.
    #[arg(long)]
    pub plots: Option<PathBuf>,
}

/// The file the table with its fit goes to: `--out` (a new file, never
/// the table read), or with `--in-place` the table itself.
fn destination(common: &Common, a: &FitArgs) -> anyhow::Result<PathBuf> {
    let table = a.table.display();
    match (&common.out, a.in_place) {
        (Some(_), true) => anyhow::bail!(
            "--out and --in-place exclude each other (--in-place rewrites --table {table})"
        ),
        (Some(out), false) if same_file(out, &a.table) => anyhow::bail!(
            "--out {} is the --table file: pass --in-place to rewrite it, or give --out a new path",
            out.display()
        ),
        (Some(out), false) => Ok(out.clone()),
        (None, true) => Ok(a.table.clone()),
        (None, false) => anyhow::bail!(
            "give --out FILE (a new file: the table with its fit), or --in-place to rewrite \
             --table {table}"
        ),
    }
}

/// The outputs: the table with its fit, and the plots; the table read must
/// be a regular file (a FIFO would block the read forever).
pub fn outputs(common: &Common, a: &FitArgs) -> anyhow::Result<Outputs> {
    aeolian_core::input::regular_file(&a.table, "--table")?;
    let out = Outputs::file(destination(common, a)?);
    let out = match &a.plots {
        Some(d) => out.and_files(crate::fit_plot::FILES.map(|n| d.join(n))),
        None => out,
    };
    Ok(if a.in_place {
        out
    } else {
        out.and_input("--table", &a.table)
    })
}

pub fn run(common: &Common, a: &FitArgs) -> anyhow::Result<()> {
    let out = destination(common, a)?;
    let table = splash::SplashTable::read_hdf5(&a.table)
        .with_context(|| format!("reading the splash table (--table {})", a.table.display()))?;
    let fit = splash::fit_table(&table)
        .with_context(|| format!("fitting the splash law to {}", a.table.display()))?;
    table.write_hdf5_with_fit(&out, Some(&fit))?;
    if let Some(d) = &a.plots {
        crate::fit_plot::write_all(d, &table, &fit)?;
    }
    if common.json {
        let laws: Vec<_> = fit
            .laws()
            .iter()
            .map(|l| {
                let names = l.form.parameter_names();
                let errors = l.errors();
                let map = |v: &[f64]| -> Map<String, serde_json::Value> {
                    names
                        .iter()
                        .zip(v)
                        .map(|(n, x)| (n.to_string(), json!(x)))
                        .collect()
                };
                let fixed: Vec<&str> = names
                    .iter()
                    .zip(&l.free)
                    .filter(|(_, f)| !**f)
                    .map(|(n, _)| *n)
                    .collect();
                json!({
                    "quantity": l.quantity.name(),
                    "form": l.form.name(),
                    "formula": l.form.formula(),
                    "citation": l.form.citation(),
                    "parameters": map(&l.params),
                    "errors": map(&errors),
                    "fixed": fixed,
                    "chi2_per_dof": l.chi2_per_dof,
                    "dof": l.dof,
                    "cells_used": l.cells_used,
                    "cells_skipped": l.cells_skipped,
                })
            })
            .collect();
        super::print_json(&json!({
            "table": a.table.display().to_string(),
            "file": out.display().to_string(),
            "plots": a.plots.as_ref().map(|d| d.display().to_string()),
            "laws": laws,
        }));
    } else {
        println!(
            "splash law fitted to {} ({} cells, {} impacts):",
            a.table.display(),
            table.axes().len(),
            table.n_impacts()
        );
        for l in fit.laws() {
            let errors = l.errors();
            let params: Vec<String> = l
                .form
                .parameter_names()
                .iter()
                .enumerate()
                .map(|(i, n)| {
                    if l.free[i] {
                        format!(
                            "{n} = {} +- {}",
                            parameter(l.params[i]),
                            parameter(errors[i])
                        )
                    } else {
                        format!("{n} = 0 (fixed: not determined by the grid)")
                    }
                })
                .collect();
            println!(
                "  {:<20} {} ({})\n  {:<20} {}; chi2/dof = {} ({} dof; {} cells, {} without enough samples)",
                l.quantity.name(),
                l.form.formula(),
                l.form.citation(),
                "",
                params.join(", "),
                finite_or(l.chi2_per_dof, "undefined", |v| format!("{v:.2}")),
                l.dof,
                l.cells_used,
                l.cells_skipped
            );
        }
        println!("fit stored in {} (group /fit)", out.display());
        if let Some(d) = &a.plots {
            println!("plots in {}", d.display());
        }
    }
    Ok(())
}

/// A fitted parameter or its error for the summary: four decimals where
/// that shows four significant digits or fewer lost ones (`|v|` in
/// `[1e-2, 1e5)`), else scientific with four decimals, so that a small
/// parameter does not print as `0.0000 +- 0.0000`.
fn parameter(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-2..1e5).contains(&v.abs()) {
        format!("{v:.4}")
    } else {
        format!("{v:.4e}")
    }
}

#[cfg(test)]
mod tests {
    use super::parameter;

    #[test]
    fn small_parameters_keep_their_digits() {
        assert_eq!(parameter(2.3e-9), "2.3000e-9");
        assert_eq!(parameter(-4.5e-5), "-4.5000e-5");
        assert_eq!(parameter(0.5814), "0.5814");
        assert_eq!(parameter(33.53), "33.5300");
        assert_eq!(parameter(0.0), "0.0000");
        assert_eq!(parameter(2.5e6), "2.5000e6");
    }
}
