//! `aeolian table` with the real DEM on `configs/table_test.toml` (8 cells,
//! 32 impacts on a tiny bed): shards N = 1, 3, 4 finished in shuffled
//! orders and merged give the serial build's bytes; a shard killed with
//! SIGKILL after its first cell resumes to the same bytes; a second writer
//! of a store is refused; shards of another seed are refused by name; the
//! cell store of a finished serial build is removed; `aeolian table slurm`
//! writes scripts that `bash -n` accepts and whose `#SBATCH` lines carry the
//! resources asked for.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use serde_json::Value;

fn config() -> String {
    format!("{}/configs/table_test.toml", env!("CARGO_MANIFEST_DIR"))
}

fn aeolian() -> Command {
    Command::new(env!("CARGO_BIN_EXE_aeolian"))
}

fn ok(o: Output, what: &str) -> Output {
    assert!(
        o.status.success(),
        "{what} failed: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn json(o: &Output) -> Value {
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&o.stdout)))
}

/// `aeolian table --config table_test.toml --out OUT EXTRA...`.
fn table(out: &Path, extra: &[&str]) -> Output {
    aeolian()
        .args(["table", "--json", "--config", &config(), "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

/// The serial build's bytes (built once per test binary), and its JSON.
fn serial() -> &'static (Vec<u8>, Value) {
    static SERIAL: OnceLock<(Vec<u8>, Value)> = OnceLock::new();
    SERIAL.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("serial.h5");
        let o = ok(table(&out, &[]), "serial build");
        (std::fs::read(&out).unwrap(), json(&o))
    })
}

fn merge(out: &Path, stores: &[PathBuf]) -> Output {
    aeolian()
        .args(["table", "merge", "--json", "--out"])
        .arg(out)
        .args(stores)
        .output()
        .unwrap()
}

fn store(out: &Path, k: usize, n: usize) -> PathBuf {
    PathBuf::from(format!("{}.shard-{k}-of-{n}.cells", out.display()))
}

#[test]
fn serial_build_json_and_no_leftover_store() {
    let (bytes, v) = serial();
    assert_eq!(v["cells"], 8);
    assert_eq!(v["impacts"], 32);
    assert_eq!(v["resumed_cells"], 0);
    assert_eq!(v["shard"], "0/1");
    assert!(v["store"].is_null(), "{v}");
    let file = PathBuf::from(v["file"].as_str().unwrap());
    assert!(!bytes.is_empty());
    // rebuilding to the same --out works: the cell store was removed
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.h5");
    ok(table(&out, &[]), "first build");
    assert!(!PathBuf::from(format!("{}.cells", out.display())).exists());
    ok(table(&out, &[]), "rebuild to the same --out");
    assert_eq!(&std::fs::read(&out).unwrap(), bytes);
    assert!(file.ends_with("serial.h5"));
}

#[test]
fn shards_in_any_order_merge_to_the_serial_bytes() {
    let (serial, _) = serial();
    let dir = tempfile::tempdir().unwrap();
    for (n, order) in [(1, vec![0]), (3, vec![2, 0, 1]), (4, vec![1, 3, 0, 2])] {
        let out = dir.path().join(format!("t{n}.h5"));
        for k in order {
            let o = ok(table(&out, &["--shard", &format!("{k}/{n}")]), "a shard");
            let v = json(&o);
            assert!(v["file"].is_null(), "{v}");
            assert_eq!(v["cells"], (k..8).step_by(n).count());
        }
        // a shard writes no table; the merge does
        assert!(!out.exists());
        let stores: Vec<PathBuf> = (0..n).rev().map(|k| store(&out, k, n)).collect();
        let v = json(&ok(merge(&out, &stores), "merge"));
        assert_eq!(v["cells"], 8);
        assert_eq!(
            &std::fs::read(&out).unwrap(),
            serial,
            "N = {n}: merged table differs from the serial build"
        );
    }
}

/// Poll until `cond` or `timeout`.
fn wait_for(timeout: Duration, mut cond: impl FnMut() -> bool) -> bool {
    let t = Instant::now();
    while t.elapsed() < timeout {
        if cond() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    false
}

fn cells_in(store: &Path) -> usize {
    std::fs::read_dir(store)
        .map(|d| {
            d.filter_map(Result::ok)
                .filter(|e| {
                    let n = e.file_name();
                    let n = n.to_string_lossy();
                    n.starts_with("cell_") && n.ends_with(".h5")
                })
                .count()
        })
        .unwrap_or(0)
}

#[test]
fn a_killed_shard_resumes_to_the_same_bytes() {
    let (serial, _) = serial();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.h5");
    let s0 = store(&out, 0, 2);
    // one thread, so that cells finish one at a time and the kill lands
    // between the first and the last of the shard's 4 cells
    let mut child = aeolian()
        .args(["table", "--json", "--config", &config(), "--out"])
        .arg(&out)
        .args(["--shard", "0/2"])
        .env("RAYON_NUM_THREADS", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // while it runs, a second writer of its store is refused
    assert!(wait_for(Duration::from_secs(120), || s0
        .join("manifest.h5")
        .exists()));
    let o = table(&out, &["--shard", "0/2", "--resume"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("in use by another build"), "{err}");
    assert!(
        wait_for(Duration::from_secs(300), || cells_in(&s0) >= 1),
        "no cell finished"
    );
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert!(!status.success(), "the shard ended before the kill");
    let done = cells_in(&s0);
    assert!((1..4).contains(&done), "{done} of 4 cells done at the kill");

    let v = json(&ok(table(&out, &["--shard", "0/2", "--resume"]), "resume"));
    assert_eq!(v["resumed_cells"], done);
    ok(table(&out, &["--shard", "1/2"]), "shard 1/2");
    ok(
        merge(&out, &[store(&out, 0, 2), store(&out, 1, 2)]),
        "merge",
    );
    assert_eq!(&std::fs::read(&out).unwrap(), serial);
}

#[test]
fn shards_of_another_seed_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.h5");
    let b = dir.path().join("b.h5");
    ok(table(&a, &["--shard", "0/2"]), "shard 0/2");
    ok(
        table(&b, &["--shard", "1/2", "--set", "seed=8"]),
        "shard 1/2, seed 8",
    );
    let o = merge(&a, &[store(&a, 0, 2), store(&b, 1, 2)]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("seed: 7 vs 8"), "{err}");
    assert!(err.contains("cell 1 (V = 20 sqrt(gD)"), "{err}");
    assert!(!a.exists(), "a refused merge wrote a table");
    // and a missing shard is named
    let o = merge(&a, &[store(&a, 0, 2)]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("4 of 8 cells") && err.contains("shard 1/2"),
        "{err}"
    );
    // progress across the shards
    let o = ok(
        aeolian()
            .args(["table", "status", "--json"])
            .arg(store(&a, 0, 2))
            .output()
            .unwrap(),
        "status",
    );
    let v = json(&o);
    assert_eq!(
        (v["cells"].as_u64(), v["done"].as_u64()),
        (Some(8), Some(4))
    );
    assert_eq!(v["missing"], serde_json::json!([1, 3, 5, 7]));
}

#[test]
fn bad_shard_is_refused_before_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.h5");
    for bad in ["4/4", "1/0", "a/b", "2"] {
        let o = table(&out, &["--shard", bad]);
        assert!(!o.status.success(), "{bad}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("K/N"), "{bad}: {err}");
    }
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none());
}

#[test]
fn slurm_scripts_parse_and_carry_the_resources() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.h5");
    let o = ok(
        aeolian()
            .args(["table", "slurm", "--json", "--config", &config()])
            .args(["--shards", "5", "--partition", "short", "--time", "0:30:00"])
            .args(["--cpus-per-task", "3", "--mem", "1G", "--out"])
            .arg(&out)
            .args(["--set", "table.realizations=6"])
            .output()
            .unwrap(),
        "table slurm",
    );
    let v = json(&o);
    assert!(v["array_job"].is_null());
    let path = |k: &str| PathBuf::from(v[k].as_str().unwrap());
    for k in ["shards_script", "merge_script", "submit_script"] {
        let p = path(k);
        let o = Command::new("bash").arg("-n").arg(&p).output().unwrap();
        assert!(
            o.status.success(),
            "bash -n {}: {}",
            p.display(),
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let text = std::fs::read_to_string(path("shards_script")).unwrap();
    let sbatch: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("#SBATCH "))
        .collect();
    for want in [
        "--array=0-4",
        "--partition=short",
        "--time=0:30:00",
        "--cpus-per-task=3",
        "--mem=1G",
    ] {
        assert!(sbatch.contains(&want), "{want} missing:\n{text}");
    }
    assert!(text.contains("--resume"), "{text}");
    let merge = std::fs::read_to_string(path("merge_script")).unwrap();
    assert!(merge.contains("--partition=short") && merge.contains("table merge"));
    // the merge reads the stores from a list (not its command line)
    assert!(merge.contains("--stores-from"), "{merge}");
    let list = std::fs::read_to_string(path("stores_list")).unwrap();
    for k in 0..5 {
        assert!(
            list.contains(&format!("t.h5.shard-{k}-of-5.cells")),
            "{list}"
        );
    }
    let submit = std::fs::read_to_string(path("submit_script")).unwrap();
    assert!(submit.contains("--dependency=afterok:"), "{submit}");
    // the shards load the resolved config: the override is in it, and it
    // composes to the same text (the same provenance as a direct build)
    let cfg = std::fs::read_to_string(path("config")).unwrap();
    assert!(cfg.contains("realizations = 6"), "{cfg}");
    let again = ok(
        aeolian()
            .args(["table", "slurm", "--json", "--shards", "5", "--config"])
            .arg(path("config"))
            .arg("--job-dir")
            .arg(dir.path().join("again"))
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap(),
        "table slurm on its own config",
    );
    let again = PathBuf::from(json(&again)["config"].as_str().unwrap().to_string());
    assert_eq!(std::fs::read_to_string(again).unwrap(), cfg);
    // bad resources are refused before anything is written
    let o = aeolian()
        .args(["table", "slurm", "--shards", "0", "--out"])
        .arg(dir.path().join("bad.h5"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--shards"));
    assert!(!dir.path().join("bad.h5.slurm").exists());
}

#[test]
fn an_output_directory_is_refused_before_any_cell_is_built() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a_dir");
    std::fs::create_dir(&out).unwrap();
    let o = table(&out, &[]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("directory") && err.contains("a_dir"), "{err}");
    assert!(
        !PathBuf::from(format!("{}.cells", out.display())).exists(),
        "a cell store was started: the output was checked only after the work"
    );
    let o = merge(&out, &[dir.path().join("no_store")]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("directory"));
}
