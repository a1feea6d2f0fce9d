//! Every file poromix reads or writes, once: their names ([`names`]), the typed
//! `summary.json` ([`summary`]), the typed rows of every CSV table ([`rows`]) and
//! what each column means, with the `datapackage.json` that says it beside them ([`schema`]), the
//! resumable tables of a sweep and a study ([`journal`]), the commit of a set of files that no death can leave half
//! done and the temporaries nothing leaves behind ([`atomic`]), and the lock of every
//! folder a command writes ([`lock`]).
//!
//! Files that belong to a study carry its identity ([`identity`], a hash of the design or
//! the sweep plan), so that rows of another study are refused rather than mixed in, and
//! they are read with a bound ([`read_bounded`]) so that a huge file or a device is not read
//! without end.

pub mod atomic;
pub mod journal;
pub mod lock;
pub mod names;
pub mod rows;
pub mod schema;
pub mod summary;

use std::io::{self, Read};
use std::path::{Path, PathBuf};

/// A file of poromix's that could not be read as what it should be.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ReadError {
    /// The system could not read it.
    #[error("cannot read {}: {reason}", .path.display())]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// What the system said.
        reason: String,
    },
    /// It is not a file of the kind (`what`): what the parser said.
    #[error("{}: not a poromix {what}: {reason}", .path.display())]
    NotA {
        /// The file.
        path: PathBuf,
        /// What it should be ("summary", "sweep plan").
        what: &'static str,
        /// What the parser said.
        reason: String,
    },
    /// A sweep plan of another version.
    #[error(
        "{}: sweep plan version {found} (this poromix reads {reads}, whose plans carry the identity that keeps other sweeps' results out): run the sweep again in a new folder",
        .path.display()
    )]
    Version {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: u64,
        /// The version this poromix reads.
        reads: u64,
    },
    /// A file whose identity is not that of what it holds.
    #[error(
        "{}: the plan was edited (its identity {identity} is not that of what it holds)",
        .path.display()
    )]
    Edited {
        /// The file.
        path: PathBuf,
        /// The identity it says.
        identity: String,
    },
}

impl ReadError {
    /// The system's error reading `path`.
    pub(crate) fn unreadable(path: &Path, e: &io::Error) -> Self {
        ReadError::Unreadable {
            path: path.to_path_buf(),
            reason: e.to_string(),
        }
    }
}

/// `path`'s folder (`.` for a bare name) and file name; a path without a name of its own
/// (`.`, `a/..`) is made absolute first.
pub(crate) fn split(path: &Path) -> io::Result<(PathBuf, String)> {
    let owned;
    let path = if path.file_name().is_some() {
        path
    } else {
        owned = std::fs::canonicalize(path)?;
        &owned
    };
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} has no name of its own", path.display()),
        )
    })?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((parent, name.to_string_lossy().into_owned()))
}

/// The output folder the user named: when it is a symbolic link, the folder it points to
/// (the user's choice, followed; links inside output folders never are).
pub fn follow_out(path: &Path) -> PathBuf {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => {
            std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
        }
        _ => path.to_path_buf(),
    }
}

/// The identity of a study: 16 hex digits of the FNV-1a hash of its canonical text (a
/// check against mixing studies by accident, not a defence against forgery).
pub fn identity(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The bytes of `path`, refused (without reading further) beyond `limit` bytes.
pub fn read_bounded(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("larger than {limit} bytes, which no poromix file of its kind is"),
        ));
    }
    Ok(bytes)
}

/// [`read_bounded`] as text.
pub(crate) fn read_text_bounded(path: &Path, limit: u64) -> io::Result<String> {
    String::from_utf8(read_bounded(path, limit)?)
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))
}

/// The fields where two values of one type differ, as `path: a ≠ b` (at most `max`, then
/// "…"): what a refusal of another study's data says.
pub fn differences<T: serde::Serialize>(a: &T, b: &T, max: usize) -> String {
    fn walk(at: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<String>) {
        use serde_json::Value;
        match (a, b) {
            _ if a == b => {}
            (Value::Object(x), Value::Object(y)) => {
                for (k, v) in x {
                    let next = if at.is_empty() {
                        k.clone()
                    } else {
                        format!("{at}.{k}")
                    };
                    walk(&next, v, y.get(k).unwrap_or(&Value::Null), out);
                }
                for (k, v) in y.iter().filter(|(k, _)| !x.contains_key(*k)) {
                    walk(&format!("{at}.{k}"), &Value::Null, v, out);
                }
            }
            (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
                for (i, (v, w)) in x.iter().zip(y).enumerate() {
                    walk(&format!("{at}[{i}]"), v, w, out);
                }
            }
            _ => out.push(format!("{at}: {a} ≠ {b}")),
        }
    }
    let value = |v: &T| serde_json::to_value(v).unwrap_or(serde_json::Value::Null);
    let mut out = Vec::new();
    walk("", &value(a), &value(b), &mut out);
    if out.len() > max {
        out.truncate(max);
        out.push("…".into());
    }
    out.join("; ")
}

/// Why [`save_or_check`] refused a folder, or could not write its file.
#[derive(Debug, thiserror::Error)]
pub enum SaveError<E> {
    /// The file there could not be read (`load`'s error).
    #[error(transparent)]
    Load(E),
    /// The file there is another study's (bad input).
    #[error(
        "{} holds another {what} (its {file} differs from this one's: {differences}); choose another --out",
        dir.display()
    )]
    Differs {
        /// The folder.
        dir: PathBuf,
        /// What the file says the folder holds ("sweep", "study").
        what: String,
        /// The file's name.
        file: String,
        /// Where the two differ ([`differences`]).
        differences: String,
    },
    /// A file of a study is there without the one that says which study (bad input).
    #[error(
        "{} is there without its {file}: it may belong to another {what}; choose another --out",
        orphan.display()
    )]
    Orphan {
        /// The file or folder there.
        orphan: PathBuf,
        /// What the missing file would say the folder holds.
        what: String,
        /// The missing file's name.
        file: String,
    },
    /// The file could not be written or its folder read.
    #[error("cannot write to {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: io::Error,
    },
}

/// Writes `value` as `path`, the JSON file that says which study a folder holds (a
/// sensitivity design, a sweep plan, `what`), or, when one is there already (read by
/// `load`), checks that it is this study's (a resume). A folder of another study, or one
/// where any of `orphans` is there without the file, is refused with what differs.
pub fn save_or_check<T: serde::Serialize + PartialEq, E>(
    path: &Path,
    value: &T,
    what: &str,
    load: impl Fn(&Path) -> Result<T, E>,
    orphans: &[PathBuf],
) -> Result<(), SaveError<E>> {
    let file = path
        .file_name()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned();
    let io = |source| SaveError::Io {
        path: path.to_path_buf(),
        source,
    };
    match std::fs::symlink_metadata(path) {
        Ok(_) => {
            let old = load(path).map_err(SaveError::Load)?;
            if old != *value {
                return Err(SaveError::Differs {
                    dir: path.parent().unwrap_or(path).to_path_buf(),
                    what: what.to_string(),
                    file,
                    differences: differences(&old, value, 5),
                });
            }
            Ok(())
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            if let Some(orphan) = orphans.iter().find(|p| p.exists()) {
                return Err(SaveError::Orphan {
                    orphan: orphan.clone(),
                    what: what.to_string(),
                    file,
                });
            }
            let text = serde_json::to_string_pretty(value).map_err(|e| io(io::Error::other(e)))?;
            atomic::write_atomic(path, text.as_bytes()).map_err(io)
        }
        Err(e) => Err(io(e)),
    }
}

/// A file `precious` holding "keep" and a folder `name` beside it, in `tmp`, with a link
/// `name/link` planted to the file.
#[cfg(all(test, unix))]
pub(crate) fn planted(tmp: &Path, name: &str, link: &str) -> (PathBuf, PathBuf) {
    let precious = tmp.join("precious");
    std::fs::write(&precious, "keep").unwrap();
    let folder = tmp.join(name);
    std::fs::create_dir(&folder).unwrap();
    std::os::unix::fs::symlink(&precious, folder.join(link)).unwrap();
    (precious, folder)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identities_differences_and_bounded_reads() {
        assert_eq!(identity(b""), "cbf29ce484222325");
        assert_ne!(identity(b"seed 1"), identity(b"seed 2"));
        #[derive(serde::Serialize)]
        struct D {
            seed: u64,
            keys: Vec<&'static str>,
        }
        let (a, b) = (
            D {
                seed: 1,
                keys: vec!["a", "b"],
            },
            D {
                seed: 2,
                keys: vec!["a", "c"],
            },
        );
        assert_eq!(
            differences(&a, &b, 5),
            "keys[1]: \"b\" ≠ \"c\"; seed: 1 ≠ 2"
        );
        assert_eq!(differences(&a, &b, 1), "keys[1]: \"b\" ≠ \"c\"; …");
        assert_eq!(differences(&a, &a, 5), "");
        #[cfg(unix)]
        {
            let e = read_bounded(Path::new("/dev/zero"), 1000).unwrap_err();
            assert_eq!(e.kind(), io::ErrorKind::InvalidData);
        }
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("f");
        std::fs::write(&f, "abc").unwrap();
        assert_eq!(read_bounded(&f, 3).unwrap(), b"abc");
        assert!(read_bounded(&f, 2).is_err());
        assert_eq!(
            split(Path::new("run")).unwrap(),
            (PathBuf::from("."), "run".into())
        );
    }
}
