//! Files the user names as inputs: read only when they are regular files
//! (a FIFO would block the read forever, a device such as `/dev/zero` would
//! never end), and text only up to a size cap.

use std::fs::Metadata;
use std::io::{self, Read};
use std::path::Path;

use crate::output::with_path;

/// What `meta` is, for messages: `a regular file`, `a directory`, `a
/// symbolic link`, `a FIFO (named pipe)`, `a socket`, `a character device`,
/// `a block device`.
pub fn describe(meta: &Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_file() {
        return "a regular file";
    }
    if t.is_dir() {
        return "a directory";
    }
    if t.is_symlink() {
        return "a symbolic link";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_socket() {
            return "a socket";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
    }
    "not a regular file"
}

/// Check that `path` (`what` names it in the message, e.g. `--config`) is a
/// regular file, following links; its size in bytes.
pub fn regular_file(path: &Path, what: &str) -> io::Result<u64> {
    let meta =
        std::fs::metadata(path).map_err(|e| with_path(e, &format!("cannot read {what}"), path))?;
    if !meta.is_file() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{what} {} is {}, not a regular file: give the path of a file",
                path.display(),
                describe(&meta)
            ),
        ));
    }
    Ok(meta.len())
}

/// Read the text file `path` (see [`regular_file`]), refusing one of more
/// than `max_bytes`.
pub fn read_text(path: &Path, what: &str, max_bytes: u64) -> io::Result<String> {
    let too_large = |len: u64| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{what} {} is {len} bytes or more, larger than {max_bytes} bytes (the most a text \
                 input may hold)",
                path.display()
            ),
        )
    };
    let len = regular_file(path, what)?;
    if len > max_bytes {
        return Err(too_large(len));
    }
    let mut text = String::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(max_bytes + 1).read_to_string(&mut text))
        .map_err(|e| with_path(e, &format!("cannot read {what}"), path))?;
    if text.len() as u64 > max_bytes {
        return Err(too_large(text.len() as u64));
    }
    Ok(text)
}

/// `p` absolute, with the deepest ancestor that exists resolved (links,
/// `.` and `..`) and the rest appended.
fn resolve(p: &Path) -> Option<std::path::PathBuf> {
    let abs = std::path::absolute(p).ok()?;
    let mut base = abs.as_path();
    let mut rest = vec![];
    while base.canonicalize().is_err() {
        rest.push(base.file_name()?.to_owned());
        base = base.parent()?;
    }
    let mut r = base.canonicalize().ok()?;
    r.extend(rest.iter().rev());
    Some(r)
}

/// Do `a` and `b` name one file or directory? The same (device, inode)
/// when both exist (through links, `..` or another spelling), else the same
/// resolved path.
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (crate::lock::path_id(a), crate::lock::path_id(b)) {
        (Some(x), Some(y)) => x == y,
        (None, None) => resolve(a).is_some_and(|x| Some(x) == resolve(b)),
        _ => false,
    }
}

/// Is `inner` inside the directory `dir` (or `dir` itself), comparing the
/// resolved paths?
pub fn is_within(inner: &Path, dir: &Path) -> bool {
    match (resolve(inner), resolve(dir)) {
        (Some(i), Some(d)) => i.starts_with(d),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_file_under_two_names_is_recognised() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("t.h5");
        std::fs::write(&f, "x").unwrap();
        let sub = dir.path().join("sub");
        std::fs::create_dir(&sub).unwrap();
        assert!(same_file(&f, &sub.join("../t.h5")));
        assert!(!same_file(&f, &sub));
        assert!(same_file(&dir.path().join("new"), &sub.join("../new")));
        assert!(is_within(&sub.join("x/y.h5"), &sub));
        assert!(is_within(&dir.path().join("sub/../sub/m.h5"), &sub));
        assert!(!is_within(&f, &sub));
    }

    #[test]
    fn only_regular_files_are_read_and_only_up_to_the_cap() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("c.toml");
        std::fs::write(&f, "seed = 1\n").unwrap();
        assert_eq!(read_text(&f, "--config", 100).unwrap(), "seed = 1\n");
        let e = read_text(&f, "--config", 4).unwrap_err().to_string();
        assert!(
            e.contains("--config") && e.contains("larger than 4 bytes"),
            "{e}"
        );
        let e = read_text(dir.path(), "--config", 100)
            .unwrap_err()
            .to_string();
        assert!(e.contains("is a directory, not a regular file"), "{e}");
        #[cfg(unix)]
        {
            let e = read_text(Path::new("/dev/zero"), "--config", 100)
                .unwrap_err()
                .to_string();
            assert!(e.contains("/dev/zero is a character device"), "{e}");
        }
        let e = regular_file(&dir.path().join("none"), "--table")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("cannot read --table") && e.contains("none"),
            "{e}"
        );
    }
}
