//! Helpers of the file-safety tests (issue 23): run the binary, expect a
//! refusal, snapshot a sandbox directory to show that nothing outside the
//! named outputs changed.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The binary, ready for arguments: this build's, or the one that
/// `AEOLIAN_TEST_BIN` names (to show that a test fails on an older build).
pub fn aeolian() -> Command {
    let bin = std::env::var_os("AEOLIAN_TEST_BIN")
        .unwrap_or_else(|| env!("CARGO_BIN_EXE_aeolian").into());
    Command::new(bin)
}

/// Run `aeolian ARGS` in the directory `cwd`.
pub fn run_in(cwd: &Path, args: &[&str]) -> Output {
    aeolian()
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("run aeolian")
}

/// Start `aeolian ARGS` in `cwd` (one thread: it runs for seconds), and
/// wait until `ready` exists.
pub fn start(cwd: &Path, args: &[&str], ready: &Path) -> Child {
    let child = aeolian()
        .current_dir(cwd)
        .args(args)
        .env("RAYON_NUM_THREADS", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t = Instant::now();
    while !ready.exists() {
        assert!(
            t.elapsed() < Duration::from_secs(120),
            "{} never appeared",
            ready.display()
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    child
}

/// One short hop (add `--out`, `--set`, ...).
pub const HOP: [&str; 7] = ["hop", "--u-star", "0.4", "--speed", "1", "--angle", "40"];

/// `HOP` followed by `extra`.
pub fn hop_with<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    [&HOP[..], extra].concat()
}

/// The shipped splash table.
pub fn shipped_table() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/data/splash_table.h5"))
}

/// A copy of the shipped table at `dir/table.h5`, changed by `edit`.
pub fn tampered_table(dir: &Path, edit: impl FnOnce(&hdf5::File)) -> PathBuf {
    let p = dir.join("table.h5");
    std::fs::copy(shipped_table(), &p).unwrap();
    let f = hdf5::File::open_rw(&p).unwrap();
    edit(&f);
    f.close().unwrap();
    p
}

/// A config of the repository, by file name (`table_test.toml`).
pub fn config(name: &str) -> String {
    format!("{}/configs/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The tiny table build's config (8 cells, seconds).
pub fn table_test() -> String {
    config("table_test.toml")
}

/// stderr of `o`, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Expect `o` (of `what`) to be a refusal: exit status 1, no panic, and
/// every one of `needles` in stderr; return stderr.
pub fn refused(o: &Output, what: &str, needles: &[&str]) -> String {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{what}: rc {:?}: {err}",
        o.status.code()
    );
    assert!(!err.contains("panicked"), "{what}: {err}");
    for n in needles {
        assert!(err.contains(n), "{what}: stderr lacks {n:?}: {err}");
    }
    err
}

/// Expect success; return stdout as text.
pub fn ok(o: &Output, what: &str) -> String {
    assert!(o.status.success(), "{what} failed: {}", stderr(o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// What a sandbox entry is: its kind and, for a regular file, its bytes;
/// for a link, its target.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Entry {
    File(Vec<u8>),
    Dir,
    Link(PathBuf),
    Other,
}

impl Entry {
    /// A short description for messages (not the bytes).
    pub fn brief(e: Option<&Entry>) -> String {
        match e {
            None => "absent".into(),
            Some(Entry::File(b)) => format!("a file of {} bytes", b.len()),
            Some(Entry::Dir) => "a directory".into(),
            Some(Entry::Link(t)) => format!("a link to {}", t.display()),
            Some(Entry::Other) => "a FIFO, socket or device".into(),
        }
    }
}

/// Every entry below `root` (not following links), by path relative to it.
pub fn snapshot(root: &Path) -> BTreeMap<PathBuf, Entry> {
    let mut out = BTreeMap::new();
    let mut todo = vec![root.to_path_buf()];
    while let Some(d) = todo.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in rd.flatten() {
            let p = e.path();
            let rel = p.strip_prefix(root).unwrap().to_path_buf();
            let Ok(m) = std::fs::symlink_metadata(&p) else {
                continue;
            };
            let entry = if m.file_type().is_symlink() {
                Entry::Link(std::fs::read_link(&p).unwrap_or_default())
            } else if m.is_dir() {
                todo.push(p.clone());
                Entry::Dir
            } else if m.is_file() {
                Entry::File(std::fs::read(&p).unwrap_or_default())
            } else {
                Entry::Other
            };
            out.insert(rel, entry);
        }
    }
    out
}

/// Make a FIFO at `path` (with `mkfifo`).
pub fn mkfifo(path: &Path) {
    let s = Command::new("mkfifo").arg(path).status().expect("mkfifo");
    assert!(s.success(), "mkfifo {}", path.display());
}

/// Run `aeolian ARGS` in `cwd`; `None` (after killing it) if it has not
/// ended within `secs` seconds: it hung.
pub fn run_within(cwd: &Path, args: &[&str], secs: u64) -> Option<Output> {
    let mut cmd = aeolian();
    cmd.current_dir(cwd).args(args);
    command_within(cmd, secs)
}

/// Run `cmd`; `None` (after killing it) if it has not ended within `secs`
/// seconds. (Its output goes to files, so that a long message cannot fill a
/// pipe and stall it.)
pub fn command_within(mut cmd: Command, secs: u64) -> Option<Output> {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let file = |name: &str| std::fs::File::create(dir.path().join(name)).expect("a file");
    let mut child = cmd
        .stdout(file("stdout"))
        .stderr(file("stderr"))
        .spawn()
        .expect("run the command");
    let t = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if t.elapsed() > Duration::from_secs(secs) {
            child.kill().ok();
            child.wait().ok();
            return None;
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let read = |name: &str| std::fs::read(dir.path().join(name)).unwrap_or_default();
    Some(Output {
        status,
        stdout: read("stdout"),
        stderr: read("stderr"),
    })
}
