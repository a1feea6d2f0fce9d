//! The resumable append-only table of a study: a sweep's `index.csv` and a sensitivity
//! study's `samples.csv` (or one slice of it).
//!
//! A journal is a header and one row per finished run, appended (written whole, flushed
//! and fsynced) as each run finishes, so that a killed study keeps every row it finished.
//! Every row ends with the study's identity ([`super::identity`]): rows of another study
//! are refused rather than mixed in. Reading ([`read`]) checks the header and every row's
//! identity, leaves out a torn last row (a writer killed mid-row, even inside a character)
//! and rows of another length, and is bounded ([`Bound`]): a huge file or a device is
//! refused without being read to its end. [`Journal::open`] reads an existing journal,
//! rewriting it without what it left out, or creates it.

use super::atomic::write_atomic;
use super::rows::{self, Bound, TableError};
use csv::ByteRecord;
use std::fs::File;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// What a journal holds: its columns, the identity every row ends with, and how much of
/// it is read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// The header's columns.
    pub columns: Vec<String>,
    /// The study's identity, the last field of every row.
    pub identity: String,
    /// How much is read.
    pub bound: Bound,
}

/// The complete rows of the journal in `src` (without the header), in file order, and
/// whether any line was left out (a torn last row, a row of another length).
pub fn read(src: impl Read, layout: &Layout) -> Result<(Vec<ByteRecord>, bool), TableError> {
    let (recs, torn) = rows::records(src, layout.bound)?;
    let mut recs = recs.into_iter();
    let expected = String::from_utf8_lossy(&rows::header_line(&layout.columns)?)
        .trim_end()
        .to_string();
    let header = recs.next();
    let found = header
        .as_ref()
        .and_then(|h| rows::record_line(h).ok())
        .map(|l| String::from_utf8_lossy(&l).trim_end().to_string())
        .unwrap_or_default();
    if found != expected {
        return Err(TableError::Header { found, expected });
    }
    let mut out = Vec::new();
    let mut dropped = torn;
    for rec in recs {
        if rec.len() != layout.columns.len() {
            dropped = true;
            continue;
        }
        let id = rec.get(rec.len() - 1).unwrap_or_default();
        if id != layout.identity.as_bytes() {
            return Err(TableError::Foreign {
                row: String::from_utf8_lossy(rec.get(0).unwrap_or_default()).into_owned(),
                found: String::from_utf8_lossy(id).into_owned(),
                expected: layout.identity.clone(),
            });
        }
        out.push(rec);
    }
    Ok((out, dropped))
}

/// Where a journal could not be opened or read.
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    /// The file is not this study's journal, or cannot be read (bad input).
    #[error("{}: {source}", path.display())]
    Read {
        /// The journal.
        path: PathBuf,
        /// Why.
        source: TableError,
    },
    /// The file cannot be written (an output).
    #[error("cannot write to {}: {source}", path.display())]
    Write {
        /// The journal.
        path: PathBuf,
        /// What the system said.
        source: io::Error,
    },
}

/// An open journal: rows are appended whole, each flushed and fsynced.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: Mutex<File>,
}

impl Journal {
    /// Opens the journal `path` of `layout` and returns its complete rows: an existing one
    /// is read ([`read`]) and, when it left lines out, rewritten without them (atomically);
    /// a missing one is created with its header.
    pub fn open(path: &Path, layout: &Layout) -> Result<(Self, Vec<ByteRecord>), JournalError> {
        let write = |e: io::Error| JournalError::Write {
            path: path.to_path_buf(),
            source: e,
        };
        let rows = match File::open(path) {
            Ok(f) => {
                let (rows, dropped) = read(f, layout).map_err(|e| JournalError::Read {
                    path: path.to_path_buf(),
                    source: e,
                })?;
                if dropped {
                    let mut text = rows::header_line(&layout.columns).map_err(write)?;
                    for r in &rows {
                        text.extend(rows::record_line(r).map_err(write)?);
                    }
                    write_atomic(path, &text).map_err(write)?;
                }
                rows
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                let header = rows::header_line(&layout.columns).map_err(write)?;
                write_atomic(path, &header).map_err(write)?;
                Vec::new()
            }
            Err(e) => {
                return Err(JournalError::Read {
                    path: path.to_path_buf(),
                    source: e.into(),
                });
            }
        };
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(write)?;
        Ok((
            Self {
                path: path.to_path_buf(),
                file: Mutex::new(file),
            },
            rows,
        ))
    }

    /// The journal's file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends one row's line (with its `\n`, from [`rows`]) and waits until it is on disk.
    pub fn append(&self, line: &[u8]) -> io::Result<()> {
        let mut file = self
            .file
            .lock()
            .map_err(|_| io::Error::other("the journal's lock is poisoned"))?;
        file.write_all(line)?;
        file.flush()?;
        file.sync_data()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout() -> Layout {
        Layout {
            columns: vec!["run".into(), "x".into(), "study".into()],
            identity: "id".into(),
            bound: Bound {
                row_bytes: 1000,
                lines: 10,
            },
        }
    }

    /// A journal is created with its header, appended to, reopened with its rows, its torn
    /// last row dropped from the file; another study's rows or header are refused.
    #[test]
    fn a_journal_resumes_drops_its_torn_row_and_refuses_others() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("j.csv");
        let (j, rows) = Journal::open(&path, &layout()).unwrap();
        assert!(rows.is_empty());
        j.append(b"0,\"a,b\",id\n").unwrap();
        j.append(b"1,c,id\n").unwrap();
        drop(j);
        // A killed writer's half row, cut inside the two bytes of an "é".
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap();
        f.write_all(&"2,é".as_bytes()[..3]).unwrap();
        drop(f);
        let (j, rows) = Journal::open(&path, &layout()).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(&rows[0][1], b"a,b");
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "run,x,study\n0,\"a,b\",id\n1,c,id\n"
        );
        j.append(b"2,d,id\n").unwrap();
        assert_eq!(Journal::open(&path, &layout()).unwrap().1.len(), 3);
        let other = Layout {
            identity: "other".into(),
            ..layout()
        };
        let e = Journal::open(&path, &other).unwrap_err();
        assert!(
            e.to_string()
                .contains("the row of 0 is of id, not of other"),
            "{e}"
        );
        let wider = Layout {
            columns: vec!["run".into(), "y".into(), "study".into()],
            ..layout()
        };
        let e = Journal::open(&path, &wider).unwrap_err();
        assert!(matches!(
            e,
            JournalError::Read {
                source: TableError::Header { .. },
                ..
            }
        ));
    }
}
