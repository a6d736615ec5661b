//! `cargo xtask`: the two set-up commands of the README.
//!
//! * `cargo xtask run [ARGS...]`  builds in release mode and runs `aeolian run`
//!   (the main job) on the built-in default config, passing ARGS through.
//! * `cargo xtask test [ARGS...]` runs the whole test suite
//!   (`cargo test --workspace --release`), passing ARGS through.
//!
//! Both first make sure the system libraries the build links against are
//! present: HDF5 (`hdf5-metno`) and fontconfig (plotters' text layout), with
//! `pkg-config`, a C toolchain and a font. When `pkg-config --exists hdf5
//! fontconfig` fails it installs Debian's packages [`PACKAGES`] with `apt-get`
//! (directly as root, through `sudo` otherwise).
//!
//! This crate has no dependencies so that it builds on a machine that has
//! nothing but the Rust toolchain.

use std::process::{Command, ExitCode};

/// Debian packages the build and the plots need.
const PACKAGES: [&str; 5] = [
    "build-essential",
    "pkg-config",
    "libhdf5-dev",
    "libfontconfig1-dev",
    "fonts-dejavu-core",
];

fn have_system_libraries() -> bool {
    Command::new("pkg-config")
        .args(["--exists", "hdf5", "fontconfig"])
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
        .unwrap_or(false)
}

fn apt(args: &[&str]) -> bool {
    let (prog, mut full): (&str, Vec<&str>) = if is_root() {
        ("apt-get", vec![])
    } else {
        ("sudo", vec!["apt-get"])
    };
    full.extend_from_slice(args);
    Command::new(prog)
        .args(&full)
        .env("DEBIAN_FRONTEND", "noninteractive")
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

fn ensure_system_libraries() -> Result<(), String> {
    if have_system_libraries() {
        return Ok(());
    }
    eprintln!(
        "xtask: system HDF5 or fontconfig not found (pkg-config); installing {} with apt-get",
        PACKAGES.join(" ")
    );
    if !apt(&["update", "-qq"]) {
        return Err("`apt-get update` failed".into());
    }
    let mut install = vec!["install", "-y", "-qq"];
    install.extend_from_slice(&PACKAGES);
    if !apt(&install) {
        return Err(format!("`apt-get install {}` failed", PACKAGES.join(" ")));
    }
    if !have_system_libraries() {
        return Err(
            "packages installed but `pkg-config --exists hdf5 fontconfig` still fails".into(),
        );
    }
    Ok(())
}

fn cargo(args: &[String]) -> ExitCode {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    match Command::new(cargo).args(args).status() {
        Ok(s) if s.success() => ExitCode::SUCCESS,
        Ok(s) => ExitCode::from(s.code().unwrap_or(1).clamp(1, 255) as u8),
        Err(e) => {
            eprintln!("xtask: could not start cargo: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The cargo command line of `cargo xtask run ARGS`: `aeolian run ARGS`.
/// A leading `--` (`cargo xtask run -- --json`, which separates cargo's
/// arguments from ours) is not passed on: `aeolian run` would refuse it.
fn run_args(args: &[String]) -> Vec<String> {
    let args = match args.first().map(String::as_str) {
        Some("--") => &args[1..],
        _ => args,
    };
    ["run", "--release", "--bin", "aeolian", "--", "run"]
        .iter()
        .map(|s| s.to_string())
        .chain(args.iter().cloned())
        .collect()
}

fn main() -> ExitCode {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    if args.is_empty() {
        eprintln!("usage: cargo xtask <run|test|deps> [ARGS...]");
        return ExitCode::FAILURE;
    }
    let task = args.remove(0);
    if let Err(e) = ensure_system_libraries() {
        eprintln!("xtask: {e}");
        return ExitCode::FAILURE;
    }
    let to = |head: &[&str]| -> Vec<String> {
        head.iter()
            .map(|s| s.to_string())
            .chain(args.iter().cloned())
            .collect()
    };
    match task.as_str() {
        "deps" => ExitCode::SUCCESS,
        "run" => cargo(&run_args(&args)),
        "test" => cargo(&to(&["test", "--workspace", "--release"])),
        other => {
            eprintln!("xtask: unknown task `{other}` (expected run, test or deps)");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_passes_its_arguments_to_aeolian_run() {
        let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        let tail = ["--", "run", "--json"];
        for given in [s(&["--json"]), s(&["--", "--json"])] {
            let a = run_args(&given);
            assert_eq!(a[a.len() - 3..], s(&tail), "{given:?}");
        }
    }
}
