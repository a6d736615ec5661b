//! `aeolian`: the command-line driver of the coupled saltation model.
//!
//! Every subcommand takes `--config FILE` (default: the built-in default
//! config, `configs/default.toml`), repeatable `--set section.key=value`
//! overrides, `--out PATH` and `--json` (a machine-readable summary on stdout
//! instead of the human table). See README.md.

mod commands;
mod config;
mod fit_plot;
mod progress;
mod trace_io;
mod transport;

use std::path::PathBuf;

use clap::{Args, Parser};

/// Options shared by every subcommand.
#[derive(Debug, Clone, Args)]
pub struct Common {
    /// TOML config file (default: the built-in default config).
    #[arg(long, global = true)]
    pub config: Option<PathBuf>,
    /// Override a config value, `section.key=value` (repeatable).
    #[arg(long = "set", global = true, value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Output file or directory (default depends on the subcommand, under `out/`).
    #[arg(long, global = true)]
    pub out: Option<PathBuf>,
    /// Print a machine-readable JSON summary on stdout instead of the table.
    #[arg(long, global = true)]
    pub json: bool,
}

impl Common {
    pub fn load_config(&self) -> anyhow::Result<config::Config> {
        config::load(self.config.as_deref(), &self.set)
    }
    /// `--out`, or `default` when absent.
    pub fn out_or(&self, default: &str) -> PathBuf {
        self.out.clone().unwrap_or_else(|| PathBuf::from(default))
    }
}

#[derive(Debug, Parser)]
#[command(
    name = "aeolian",
    version,
    about = "Coupled DEM splash / saltation model of aeolian sand transport"
)]
struct Cli {
    #[command(flatten)]
    common: Common,
    #[command(subcommand)]
    command: commands::Command,
}

/// Git commit of the source tree, from build.rs (`unknown` outside a checkout).
pub const GIT_COMMIT: &str = env!("AEOLIAN_GIT_COMMIT");

/// Provenance of an output written under `cfg`.
pub fn provenance(cfg: &config::Config) -> aeolian_core::output::Provenance {
    aeolian_core::output::Provenance::new(
        cfg.to_toml(),
        env!("CARGO_PKG_VERSION"),
        GIT_COMMIT,
        cfg.seed,
    )
}

/// Provenance whose creation time is the config's `seed`-independent fixed
/// epoch: used where an output must be bit-identical across interrupted and
/// uninterrupted builds (the splash table). The build time is not recorded.
pub fn provenance_fixed_time(cfg: &config::Config) -> aeolian_core::output::Provenance {
    let mut p = provenance(cfg);
    p.created = "unrecorded (bit-reproducible build)".to_string();
    p
}

/// Give SIGPIPE back its default action (terminate quietly). The Rust
/// runtime ignores it, so that writing to a closed pipe
/// (`aeolian run --json | head -1`) returns an error, on which `println!`
/// panics; a command-line tool should end as `cat` does instead. Result
/// files are written atomically (docs/hdf5.md), so the signal cannot leave
/// one half-written.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in `main`, before any other thread exists;
    // SIG_DFL is a valid disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> std::process::ExitCode {
    restore_default_sigpipe();
    let cli = Cli::parse();
    match commands::dispatch(&cli.common, &cli.command) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // a value echoed back is shortened (a 100 000-digit --set, a
            // 309-digit 1e308)
            eprintln!(
                "error: {}",
                aeolian_core::validate::shorten_message(&format!("{e:#}"))
            );
            std::process::ExitCode::FAILURE
        }
    }
}
