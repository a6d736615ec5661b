//! Advisory locks that name their holder.
//!
//! Every lock is an exclusive `flock` (through `fd-lock`) on a lock file,
//! released by the kernel when the process ends, however it ends. The holder
//! writes who it is into the lock file ([`holder_text`]: process id, host,
//! start time, command line), so that a refused second writer is told which
//! process has it ([`holder`]), and never mistakes a running writer for an
//! earlier, interrupted one.
//!
//! * [`try_exclusive`]: the lock on a lock file that stays (a cell store's
//!   `lock`), [`is_held`] to ask whether a writer holds it now.
//! * [`OutputLock`]: the right to write one output (a result file, or a
//!   directory that holds a set of results), on a hidden lock file removed
//!   when the lock is released.

use std::collections::HashSet;
use std::fs::File;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::output::{parent_dir, with_path};

/// At most this many bytes of a lock file are read back as its holder.
const MAX_HOLDER_BYTES: u64 = 1024;

/// At most this many characters of the command line are recorded.
const MAX_COMMAND_CHARS: usize = 200;

/// Who this process is, as a lock records it: `process 1234 on host since
/// 2026-12-12T07:32:41Z: aeolian run --out x`.
pub fn holder_text() -> String {
    let host = ["/proc/sys/kernel/hostname", "/etc/hostname"]
        .iter()
        .find_map(|p| std::fs::read_to_string(p).ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "this host".to_string());
    let command: Vec<String> = std::env::args().collect();
    format!(
        "process {} on {host} since {}: {}",
        std::process::id(),
        crate::output::iso8601_now(),
        crate::validate::shorten(&command.join(" "), MAX_COMMAND_CHARS)
    )
}

/// The holder recorded in the lock file `path` (see [`holder_text`]).
pub fn holder(path: &Path) -> String {
    let mut text = String::new();
    let read = File::open(path).and_then(|f| f.take(MAX_HOLDER_BYTES).read_to_string(&mut text));
    match read {
        Ok(_) if !text.trim().is_empty() => text.trim().to_string(),
        _ => "a process that has not recorded itself in the lock file yet".to_string(),
    }
}

/// Take the exclusive lock of the open lock file `file` without waiting and
/// record this process as its holder; `None` if another holds it.
pub fn try_exclusive(file: File) -> io::Result<Option<fd_lock::RwLock<File>>> {
    let mut lock = fd_lock::RwLock::new(file);
    match lock.try_write() {
        Ok(guard) => {
            // best effort: a lock whose holder text could not be written
            // (a full disk) still excludes a second writer
            let mut f: &File = &guard;
            let _ = f
                .set_len(0)
                .and_then(|()| f.write_all(holder_text().as_bytes()));
            // The flock lives as long as the file descriptor: the guard is
            // forgotten and the lock released when `lock` is dropped.
            std::mem::forget(guard);
        }
        Err(e) if e.kind() == io::ErrorKind::WouldBlock => return Ok(None),
        Err(e) => return Err(e),
    }
    Ok(Some(lock))
}

/// Does a process hold the lock of the lock file `path` now? (`false` when
/// there is no lock file.)
pub fn is_held(path: &Path) -> io::Result<bool> {
    let file = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(with_path(e, "cannot open the lock file", path)),
    };
    let lock = fd_lock::RwLock::new(file);
    match lock.try_read() {
        Ok(_) => Ok(false),
        Err(e) if e.kind() == io::ErrorKind::WouldBlock => Ok(true),
        Err(e) => Err(with_path(e, "cannot lock", path)),
    }
}

/// Create `dir` and its missing ancestors; the directories created, outermost
/// first (so that a caller can remove them again if they stay empty).
pub fn create_dirs(dir: &Path) -> io::Result<Vec<PathBuf>> {
    let mut missing = vec![];
    let mut d = dir.to_path_buf();
    while !d.as_os_str().is_empty() && std::fs::symlink_metadata(&d).is_err() {
        missing.push(d.clone());
        d = d.parent().map(Path::to_path_buf).unwrap_or_default();
    }
    missing.reverse();
    for d in &missing {
        match std::fs::create_dir(d) {
            Ok(()) => {}
            // another process made it in between
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && d.is_dir() => {}
            Err(e) => return Err(with_path(e, "cannot create the directory", d)),
        }
    }
    Ok(missing)
}

/// Lock files this process holds (a process never refuses itself: an outer
/// [`OutputLock`] held over a whole build covers the writes inside it).
static HELD: Mutex<Option<HashSet<PathBuf>>> = Mutex::new(None);

fn held() -> std::sync::MutexGuard<'static, Option<HashSet<PathBuf>>> {
    HELD.lock().unwrap_or_else(|e| e.into_inner())
}

/// Exclusive right to write an output: an advisory write lock on a hidden
/// lock file (`.<name>.lock` beside a result file, `.aeolian.lock` inside a
/// result directory), removed on drop. A second process asking for it gets
/// an error that names the output and the holder.
///
/// Protocol: open-or-create the lock file, take the lock without waiting,
/// then check that the lock file on disk is still the one locked (a holder
/// that finished may have removed it in between); the holder removes the lock
/// file before it unlocks.
#[derive(Debug)]
pub struct OutputLock {
    lock_path: PathBuf,
    /// `Some` when this guard owns the lock; `None` when an outer guard of
    /// this process already holds it.
    file: Option<fd_lock::RwLock<File>>,
}

/// File name of the lock of a result directory, inside it.
pub const DIR_LOCK_NAME: &str = ".aeolian.lock";

impl OutputLock {
    /// The lock file of the result file `path`: `.<name>.lock` in its directory.
    pub fn lock_path(path: &Path) -> PathBuf {
        let dir = parent_dir(path);
        let dir = dir.canonicalize().unwrap_or(dir);
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "output".to_string());
        dir.join(format!(".{name}.lock"))
    }

    /// Take the lock of the result file `path` or refuse at once (its
    /// directory is created if needed).
    pub fn acquire(path: &Path) -> io::Result<Self> {
        create_dirs(&parent_dir(path))?;
        Self::acquire_at(path, Self::lock_path(path))
    }

    /// Take the lock of the result directory `dir` (which must exist), a
    /// set of results written together, or refuse at once.
    pub fn acquire_dir(dir: &Path) -> io::Result<Self> {
        let dir = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
        Self::acquire_at(&dir, dir.join(DIR_LOCK_NAME))
    }

    fn acquire_at(output: &Path, lock_path: PathBuf) -> io::Result<Self> {
        if held().get_or_insert_with(HashSet::new).contains(&lock_path) {
            return Ok(Self {
                lock_path,
                file: None,
            });
        }
        let busy = || {
            io::Error::new(
                io::ErrorKind::WouldBlock,
                format!(
                    "{} is being written by another process ({}; lock {}); refusing a second \
                     writer: wait for it to end or stop it, then retry",
                    output.display(),
                    holder(&lock_path),
                    lock_path.display()
                ),
            )
        };
        for _attempt in 0..8 {
            let file = std::fs::OpenOptions::new()
                .create(true)
                .truncate(false)
                .write(true)
                .open(&lock_path)
                .map_err(|e| with_path(e, "cannot create the lock file", &lock_path))?;
            let id = file_id(&file);
            let Some(lock) =
                try_exclusive(file).map_err(|e| with_path(e, "cannot lock", &lock_path))?
            else {
                return Err(busy());
            };
            if id.is_some() && id == path_id(&lock_path) {
                held()
                    .get_or_insert_with(HashSet::new)
                    .insert(lock_path.clone());
                return Ok(Self {
                    lock_path,
                    file: Some(lock),
                });
            }
            // the previous holder removed the file after we opened it: retry
        }
        Err(busy())
    }
}

/// (device, inode) of an open file.
#[cfg(unix)]
fn file_id(f: &File) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    f.metadata().ok().map(|m| (m.dev(), m.ino()))
}

/// (device, inode) of the file at `path`.
#[cfg(unix)]
pub(crate) fn path_id(path: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn file_id(_: &File) -> Option<(u64, u64)> {
    Some((0, 0))
}

#[cfg(not(unix))]
pub(crate) fn path_id(path: &Path) -> Option<(u64, u64)> {
    path.exists().then_some((0, 0))
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        if let Some(file) = self.file.take() {
            let _ = std::fs::remove_file(&self.lock_path);
            held()
                .get_or_insert_with(HashSet::new)
                .remove(&self.lock_path);
            drop(file);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_holder_is_recorded_and_read_back() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("lock");
        let f = File::create(&p).unwrap();
        let lock = try_exclusive(f).unwrap().expect("free");
        let h = holder(&p);
        assert!(
            h.starts_with(&format!("process {} on ", std::process::id())),
            "{h}"
        );
        assert!(is_held(&p).unwrap());
        // a second open file description is refused (as a second process is)
        assert!(try_exclusive(File::open(&p).unwrap()).unwrap().is_none());
        drop(lock);
        assert!(!is_held(&p).unwrap());
        assert!(!is_held(&dir.path().join("none")).unwrap());
        std::fs::write(&p, "").unwrap();
        assert!(holder(&p).contains("not recorded"), "{}", holder(&p));
    }

    #[test]
    fn create_dirs_lists_what_it_created() {
        let dir = tempfile::tempdir().unwrap();
        let deep = dir.path().join("a/b/c");
        let made = create_dirs(&deep).unwrap();
        assert_eq!(
            made,
            vec![dir.path().join("a"), dir.path().join("a/b"), deep.clone()]
        );
        assert!(create_dirs(&deep).unwrap().is_empty());
    }

    #[test]
    fn a_directory_lock_names_its_holder() {
        let dir = tempfile::tempdir().unwrap();
        let lock_file = dir.path().join(DIR_LOCK_NAME);
        let other = File::create(&lock_file).unwrap();
        let _held = try_exclusive(other).unwrap().unwrap();
        // this process holds it through another description: not re-entrant
        // (the HELD set only knows OutputLocks)
        let e = OutputLock::acquire_dir(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains("another process") && e.contains(&format!("process {}", std::process::id())),
            "{e}"
        );
    }
}
