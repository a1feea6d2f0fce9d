//! One lock for every folder or file a command writes.
//!
//! A lock is an advisory exclusive lock (`flock(2)`) on a small hidden file, taken without
//! waiting and released when the process ends however it ends (even SIGKILL). A folder that
//! is written file by file and never swapped (a sweep's, a study's) is locked inside, by
//! [`super::names::LOCK_FILE`] (a study's `report/` set is committed under that lock); a
//! folder that a commit swaps as a whole ([`super::atomic`]: a run's, `reproduce`'s,
//! `steady`'s) and a slice file are locked beside, in their parent, by `.NAME.poromix-lock`
//! ([`super::names::lock_beside`]), since a lock inside a folder that is swapped away would
//! lock nothing. Lock files are left in place (empty): removing one
//! while another process opens it would let two processes hold "the" lock.
//!
//! A lock file that is a symbolic link is never followed: it is opened with `O_NOFOLLOW`
//! and refused.
//!
//! On a network file system shared by cluster nodes (the `--emit-jobs` workflow) the lock
//! holds across nodes only where the mount forwards `flock` to the server: Linux's NFS
//! client does (as a whole-file POSIX lock through NLM on NFSv3, natively on NFSv4) unless
//! the file system is mounted `nolock` or `local_lock=flock|all`, where each node sees only
//! its own locks. A node that dies keeps its locks until the server's lease expires
//! (NFSv4: about 90 s). The workflow does not depend on it: every job writes its own run
//! folder or slice file, so the lock only stops the same job from running twice at once.

use super::names::{LOCK_FILE, lock_beside};
use std::fs::File;
use std::io;
use std::path::{Path, PathBuf};

/// A held lock: released when dropped (or when the process ends).
#[derive(Debug)]
pub struct Lock {
    _file: File,
    path: PathBuf,
}

impl Lock {
    /// Locks the folder `dir` (created if needed) from inside: `dir/.poromix.lock`.
    pub fn inside(dir: &Path) -> io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        Self::at(&dir.join(LOCK_FILE), dir)
    }

    /// Locks the file or folder `target` from its parent (created if needed):
    /// `PARENT/.NAME.poromix-lock`.
    pub fn beside(target: &Path) -> io::Result<Self> {
        let (parent, name) = super::split(target)?;
        std::fs::create_dir_all(&parent)?;
        Self::at(&parent.join(lock_beside(&name)), target)
    }

    /// Locks the folder `dir` that a command writes file by file (a sweep's, a study's) from
    /// inside ([`Lock::inside`]) and removes the stale temporaries a killed command left
    /// there ([`super::atomic::remove_stale_files`]).
    pub fn folder(dir: &Path) -> io::Result<Self> {
        let lock = Self::inside(dir)?;
        super::atomic::remove_stale_files(dir, &lock)?;
        Ok(lock)
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn at(path: &Path, what: &Path) -> io::Result<Self> {
        let mut options = File::options();
        options.create(true).truncate(false).write(true);
        #[cfg(unix)]
        std::os::unix::fs::OpenOptionsExt::custom_flags(&mut options, libc::O_NOFOLLOW);
        let file = options.open(path).map_err(|e| {
            if is_symlink(path) {
                io::Error::new(
                    e.kind(),
                    format!(
                        "its lock {} is a symbolic link, which poromix does not follow; remove it",
                        path.display()
                    ),
                )
            } else {
                e
            }
        })?;
        file.try_lock().map_err(|e| match e {
            std::fs::TryLockError::WouldBlock => io::Error::new(
                io::ErrorKind::ResourceBusy,
                format!(
                    "another poromix command is writing into {} (it holds {}); wait for it or choose another output",
                    what.display(),
                    path.display()
                ),
            ),
            std::fs::TryLockError::Error(e) => e,
        })?;
        Ok(Self {
            _file: file,
            path: path.to_path_buf(),
        })
    }
}

fn is_symlink(path: &Path) -> bool {
    std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_is_refused_until_the_first_is_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let run = dir.path().join("run");
        let held = Lock::beside(&run).unwrap();
        assert_eq!(held.path(), dir.path().join(".run.poromix-lock"));
        let e = Lock::beside(&run).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::ResourceBusy);
        assert!(e.to_string().contains("another poromix command"), "{e}");
        drop(held);
        Lock::beside(&run).unwrap();
        let inside = Lock::inside(&run).unwrap();
        assert_eq!(inside.path(), run.join(LOCK_FILE));
        assert!(Lock::inside(&run).is_err());
    }

    #[cfg(unix)]
    #[test]
    fn a_planted_lock_link_is_not_followed() {
        let dir = tempfile::tempdir().unwrap();
        let (target, sweep) = super::super::planted(dir.path(), "sweep", LOCK_FILE);
        let e = Lock::inside(&sweep).unwrap_err();
        assert!(e.to_string().contains("symbolic link"), "{e}");
        std::os::unix::fs::symlink(
            dir.path().join("absent"),
            dir.path().join(".run.poromix-lock"),
        )
        .unwrap();
        assert!(Lock::beside(&dir.path().join("run")).is_err());
        assert!(!dir.path().join("absent").exists());
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep");
    }
}
