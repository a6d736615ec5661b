//! Atomic, exclusive output and provenance.
//!
//! A result file is either absent or complete: it is written under a unique
//! temporary name in the same directory ([`tempfile`]) and renamed into place
//! (rename is atomic on POSIX file systems), so an interrupted run never
//! leaves a truncated file where a finished one is expected, and two writers
//! never share a temporary file.
//!
//! Concurrent writers of one path are refused, not interleaved: a writer holds
//! an advisory lock ([`OutputLock`], [`crate::lock`]) on a hidden sibling
//! `.<name>.lock` for as long as it writes, and a second writer gets an error
//! naming the path and the process that holds it.
//!
//! Only a regular file is ever replaced: a directory, symbolic link, FIFO,
//! socket or device where a result should go is refused, naming it
//! ([`refuse_non_regular`]). [`check_output_path`] and [`check_output_dir`]
//! let a command refuse an unusable output path before its work starts,
//! without creating anything.

use std::io;
use std::path::{Path, PathBuf};

pub use crate::lock::OutputLock;

/// Permissions of a finished result file (`rw-r--r--`; the temporary file is
/// created `rw-------`).
const RESULT_MODE: u32 = 0o644;

/// `err` with `path` and what was being done in its message.
pub(crate) fn with_path(err: io::Error, what: &str, path: &Path) -> io::Error {
    io::Error::new(err.kind(), format!("{what} {}: {err}", path.display()))
}

/// The directory `path` is written into (`.` for a bare file name).
pub fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Refuse to write a result over anything but a regular file: a directory,
/// a symbolic link, a FIFO, a socket or a device at `path` is named and
/// left alone (renaming a result onto it would replace it, `/dev/null`
/// included when run as root). Nothing at `path` is fine.
pub fn refuse_non_regular(path: &Path) -> io::Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_file() => Ok(()),
        Ok(m) if m.is_dir() => Err(io::Error::new(
            io::ErrorKind::IsADirectory,
            format!(
                "output {} is an existing directory, not a file path",
                path.display()
            ),
        )),
        Ok(m) => Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "output {} is {}, not a regular file: refusing to replace it (a result is \
                 written as a new regular file); give another path, or remove it first",
                path.display(),
                crate::input::describe(&m)
            ),
        )),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
        // e.g. a file where a directory of the path should be: the check
        // of the directory names it
        Err(e) if e.kind() == io::ErrorKind::NotADirectory => Ok(()),
        Err(e) => Err(with_path(e, "cannot use the output", path)),
    }
}

/// Check, before any work and without creating anything, that a result can
/// be written at `path`: nothing or a regular file is there
/// ([`refuse_non_regular`]), and its directory exists and is writable or can
/// be created ([`check_output_dir`]). The error names the path and the
/// reason.
pub fn check_output_path(path: &Path) -> io::Result<()> {
    refuse_non_regular(path)?;
    check_output_dir(&parent_dir(path))
}

/// Check, without creating anything, that `dir` can be used as an output
/// directory: it is a writable directory, or the first of its ancestors
/// that exists is one (so that `dir` can be created).
pub fn check_output_dir(dir: &Path) -> io::Result<()> {
    let mut d = dir.to_path_buf();
    loop {
        match std::fs::metadata(&d) {
            Ok(m) if m.is_dir() => break,
            Ok(m) => {
                let to_make = if d == dir {
                    String::new()
                } else {
                    format!(
                        " (so the output directory {} cannot be made)",
                        dir.display()
                    )
                };
                return Err(io::Error::new(
                    io::ErrorKind::NotADirectory,
                    format!(
                        "{} exists and is not a directory: it is {}{to_make}",
                        d.display(),
                        crate::input::describe(&m)
                    ),
                ));
            }
            Err(_) if std::fs::symlink_metadata(&d).is_ok() => {
                return Err(io::Error::new(
                    io::ErrorKind::NotFound,
                    format!(
                        "{} is a symbolic link to nothing: it cannot hold the output {}",
                        d.display(),
                        dir.display()
                    ),
                ));
            }
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::NotFound | io::ErrorKind::NotADirectory
                ) =>
            {
                d = parent_dir(&d);
                if d == Path::new(".") && std::fs::metadata(&d).is_err() {
                    return Err(with_path(e, "cannot use the output directory", dir));
                }
            }
            Err(e) => return Err(with_path(e, "cannot use the output directory", &d)),
        }
    }
    tempfile::Builder::new()
        .prefix(".aeolian-probe")
        .tempfile_in(&d)
        .map(drop)
        .map_err(|e| with_path(e, "cannot write into", &d))
}

/// Write a file atomically and exclusively: refuse a `path` that is not a
/// regular file ([`refuse_non_regular`]), lock it ([`OutputLock`]), let
/// `write` fill a fresh temporary file in the same directory, then rename it
/// onto `path`. On error the temporary file is removed and `path` is left
/// as it was. Every I/O error names the path.
pub fn write_atomically<E>(path: &Path, write: impl FnOnce(&Path) -> Result<(), E>) -> Result<(), E>
where
    E: From<io::Error>,
{
    refuse_non_regular(path)?;
    let _lock = OutputLock::acquire(path)?;
    let dir = parent_dir(path);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(&dir)
        .map_err(|e| with_path(e, "cannot create a temporary file in", &dir))?;
    write(tmp.path())?;
    set_result_mode(tmp.path()).map_err(|e| with_path(e, "cannot set permissions of", path))?;
    // again: something else may have been put there while `write` ran
    refuse_non_regular(path)?;
    tmp.persist(path)
        .map_err(|e| with_path(e.error, "cannot rename the finished file onto", path))?;
    Ok(())
}

#[cfg(unix)]
fn set_result_mode(p: &Path) -> io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(p, std::fs::Permissions::from_mode(RESULT_MODE))
}

#[cfg(not(unix))]
fn set_result_mode(_: &Path) -> io::Result<()> {
    let _ = RESULT_MODE;
    Ok(())
}

/// Write a text file atomically.
pub fn write_text_atomically(path: &Path, text: &str) -> io::Result<()> {
    write_atomically(path, |tmp| std::fs::write(tmp, text))
}

/// Where a result came from, stored beside every HDF5 result.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// The full config, as TOML text.
    pub config_toml: String,
    /// Version of the crate that wrote the file.
    pub crate_version: String,
    /// Git commit of the source tree, or `unknown`.
    pub git_commit: String,
    /// Master seed of the run.
    pub seed: u64,
    /// Creation time, ISO 8601 UTC (`2026-12-12T07:32:41Z`).
    pub created: String,
}

impl Provenance {
    pub fn new(config_toml: String, crate_version: &str, git_commit: &str, seed: u64) -> Self {
        Self {
            config_toml,
            crate_version: crate_version.to_string(),
            git_commit: git_commit.to_string(),
            seed,
            created: iso8601_now(),
        }
    }

    /// Store as attributes of an HDF5 group (usually the file's root).
    pub fn write_hdf5(&self, group: &hdf5::Group) -> hdf5::Result<()> {
        write_str_attr(group, "config_toml", &self.config_toml)?;
        write_str_attr(group, "crate_version", &self.crate_version)?;
        write_str_attr(group, "git_commit", &self.git_commit)?;
        write_str_attr(group, "created", &self.created)?;
        group
            .new_attr::<u64>()
            .create("seed")?
            .write_scalar(&self.seed)?;
        Ok(())
    }

    /// Read back what [`Self::write_hdf5`] stored.
    pub fn read_hdf5(group: &hdf5::Group) -> hdf5::Result<Self> {
        Ok(Self {
            config_toml: read_str_attr(group, "config_toml")?,
            crate_version: read_str_attr(group, "crate_version")?,
            git_commit: read_str_attr(group, "git_commit")?,
            created: read_str_attr(group, "created")?,
            seed: group.attr("seed")?.read_scalar::<u64>()?,
        })
    }
}

/// Write a variable-length UTF-8 string attribute (readable by h5py as `str`).
pub fn write_str_attr(loc: &hdf5::Location, name: &str, value: &str) -> hdf5::Result<()> {
    let v: hdf5::types::VarLenUnicode = value
        .parse()
        .map_err(|e| hdf5::Error::from(format!("attribute {name}: {e}")))?;
    loc.new_attr::<hdf5::types::VarLenUnicode>()
        .create(name)?
        .write_scalar(&v)?;
    Ok(())
}

/// Read a string attribute written by [`write_str_attr`].
pub fn read_str_attr(loc: &hdf5::Location, name: &str) -> hdf5::Result<String> {
    let v: hdf5::types::VarLenUnicode = loc.attr(name)?.read_scalar()?;
    Ok(v.as_str().to_string())
}

/// Current time as ISO 8601 UTC, second resolution.
pub fn iso8601_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    iso8601_from_unix(secs)
}

/// Unix seconds to ISO 8601 UTC (proleptic Gregorian; Hinnant's
/// days-to-civil algorithm).
pub fn iso8601_from_unix(secs: i64) -> String {
    let days = secs.div_euclid(86_400);
    let rem = secs.rem_euclid(86_400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + if m <= 2 { 1 } else { 0 };
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        (rem % 3600) / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso_dates() {
        assert_eq!(iso8601_from_unix(0), "1970-01-01T00:00:00Z");
        assert_eq!(iso8601_from_unix(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(iso8601_from_unix(1_797_061_961), "2026-12-12T07:52:41Z");
    }

    fn leftovers(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.'))
            .collect()
    }

    fn assert_no_leftovers(dir: &Path) {
        let left = leftovers(dir);
        assert!(left.is_empty(), "{left:?}");
    }

    #[test]
    fn atomic_write_leaves_old_file_on_error() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_text_atomically(&p, "one").unwrap();
        let r: Result<(), io::Error> = write_atomically(&p, |tmp| {
            std::fs::write(tmp, "partial")?;
            Err(io::Error::other("interrupted"))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "one");
        assert_no_leftovers(dir.path());
    }

    #[test]
    fn temporary_files_are_unique() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        let mut seen = vec![];
        for _ in 0..2 {
            write_atomically(&p, |tmp| -> io::Result<()> {
                seen.push(tmp.to_path_buf());
                std::fs::write(tmp, "x")
            })
            .unwrap();
        }
        assert_ne!(seen[0], seen[1]);
        assert_ne!(seen[0], p);
    }

    #[test]
    fn a_second_process_writer_is_refused_with_the_path() {
        // Another open file description on the lock file stands in for a
        // second process: flock locks conflict between descriptions.
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("b.h5");
        let other = std::fs::File::create(OutputLock::lock_path(&p)).unwrap();
        let mut other = fd_lock::RwLock::new(other);
        let _g = other.try_write().unwrap();
        let e = write_text_atomically(&p, "x").unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("b.h5") && msg.contains("another process"),
            "{msg}"
        );
        assert!(!p.exists());
    }

    #[test]
    fn lock_is_reentrant_in_one_process_and_removed_after() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.h5");
        {
            let _outer = OutputLock::acquire(&p).unwrap();
            write_text_atomically(&p, "inside").unwrap();
            assert!(OutputLock::lock_path(&p).exists());
        }
        assert!(!OutputLock::lock_path(&p).exists());
        assert_no_leftovers(dir.path());
    }

    #[cfg(unix)]
    #[test]
    fn links_fifos_sockets_and_devices_are_never_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("target.txt");
        std::fs::write(&target, "keep").unwrap();
        let link = dir.path().join("link.h5");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let socket = dir.path().join("socket.h5");
        let _listener = std::os::unix::net::UnixListener::bind(&socket).unwrap();
        // a device is checked only, never written to: a regression would
        // replace the machine's /dev/null
        let e = check_output_path(Path::new("/dev/null"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("/dev/null is a character device"), "{e}");
        for (p, kind) in [
            (link.as_path(), "a symbolic link"),
            (socket.as_path(), "a socket"),
        ] {
            for e in [
                check_output_path(p).unwrap_err(),
                write_text_atomically(p, "x").unwrap_err(),
            ] {
                let e = e.to_string();
                assert!(
                    e.contains(&p.display().to_string())
                        && e.contains(kind)
                        && e.contains("refusing"),
                    "{e}"
                );
            }
        }
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep");
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
    }

    #[test]
    fn checking_an_output_creates_nothing() {
        let dir = tempfile::tempdir().unwrap();
        check_output_path(&dir.path().join("a/b/x.h5")).unwrap();
        check_output_dir(&dir.path().join("c/d")).unwrap();
        assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none());
    }

    #[test]
    fn unusable_output_paths_are_named_before_work() {
        let dir = tempfile::tempdir().unwrap();
        let e = check_output_path(dir.path()).unwrap_err().to_string();
        assert!(e.contains("existing directory"), "{e}");
        let file = dir.path().join("f");
        std::fs::write(&file, "").unwrap();
        let e = check_output_path(&file.join("x.h5"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(&file.display().to_string()), "{e}");
        let e = check_output_dir(&file).unwrap_err().to_string();
        assert!(e.contains("not a directory"), "{e}");
        let e = write_text_atomically(dir.path(), "x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("existing directory"), "{e}");
    }
}
