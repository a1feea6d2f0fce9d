//! One commit protocol for a set of files, and the temporaries it leaves nowhere.
//!
//! A set (a run folder's `probe.csv`, `fields.csv`, `summary.json`; `reproduce`'s and
//! `steady`'s whole folder; a study's `report/`; folders inside a set included) is written
//! into a fresh sibling folder, `.poromix-tmp-NAME` beside the target `NAME` ([`Staged`]);
//! once complete, every file and folder in it is fsynced, the other entries of the old
//! folder (a user's notes) are carried over as hard links, and the two folders are swapped in one
//! `renameat2(RENAME_EXCHANGE)`, the parent fsynced, the old set removed. A reader sees the
//! old complete set or the new complete set whatever instant the process dies. Where the
//! file system cannot exchange (not Linux, or NFS), the old folder is first renamed to
//! `.poromix-old-NAME` and the new one into place: a process that dies between the two
//! renames leaves no folder for an instant, and the next command into it
//! ([`Staged::create`], under the folder's lock) puts the old set back. A folder that did
//! not exist is renamed into place.
//!
//! Single files ([`write_atomic`], [`write_atomic_new`]) go through a temporary beside them
//! (`.poromix-tmp-NAME-PID-N`, created exclusively) and a rename, the parent fsynced.
//!
//! Every temporary of the running process is registered: [`remove_temporaries`] (the
//! command line's SIGINT/SIGTERM/SIGHUP handler) removes them all, and each is removed when
//! its owner is dropped (an error, a panic). Nothing survives SIGKILL, so the next command
//! into the folder removes stale ones: a run folder's stage and set-aside set by their fixed
//! names, a study's or a sweep's single-file temporaries by [`remove_stale_files`].
//!
//! Nothing inside an output folder is followed: temporaries are created exclusively
//! (`O_EXCL` and `mkdir` do not follow a planted link), a planted link where a target
//! goes is replaced, not written through, and an old set is removed without following its
//! links. Only the `--out` the user gave is followed when it is a link ([`super::follow_out`]).

use super::names::{LOCK_FILE, OLD_PREFIX, RUN_SET, TEMP_PREFIX};
use super::{lock::Lock, split};
use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// The temporaries of this process, for [`remove_temporaries`].
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Removes every temporary file and folder this process has not committed yet (what the
/// signal handler does before the process dies of the signal).
pub fn remove_temporaries() {
    let paths = match LIVE.lock() {
        Ok(mut live) => std::mem::take(&mut *live),
        Err(_) => return,
    };
    for p in paths {
        let _ = remove_any(&p);
    }
}

/// Removes a file, a link (not what it points to) or a folder with what it holds.
fn remove_any(path: &Path) -> io::Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => std::fs::remove_dir_all(path),
        Ok(_) => std::fs::remove_file(path),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(e),
    }
}

/// A registered temporary (a file or a folder), removed when dropped unless kept.
#[derive(Debug)]
struct Temp {
    path: PathBuf,
    kept: bool,
}

impl Temp {
    /// Registers `path` (before it is created, so that a signal cannot slip in between).
    fn register(path: PathBuf) -> Self {
        if let Ok(mut live) = LIVE.lock() {
            live.push(path.clone());
        }
        Self { path, kept: false }
    }

    /// The temporary has become a committed file or folder, or was never ours: forget it.
    fn keep(mut self) {
        self.kept = true;
        self.unregister();
    }

    fn unregister(&self) {
        if let Ok(mut live) = LIVE.lock() {
            live.retain(|p| *p != self.path);
        }
    }
}

impl Drop for Temp {
    fn drop(&mut self) {
        if !self.kept {
            self.unregister();
            let _ = remove_any(&self.path);
        }
    }
}

/// Fsyncs a folder, so that the renames in it are on disk.
fn sync_dir(dir: &Path) -> io::Result<()> {
    File::open(dir)?.sync_all()
}

/// A fresh temporary file `.poromix-tmp-NAME-PID-N` beside `path`, created exclusively.
fn temp_file_beside(path: &Path) -> io::Result<(Temp, File)> {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let (parent, name) = split(path)?;
    loop {
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let temp = Temp::register(parent.join(format!(
            "{}-{}-{n}",
            temp_stem(TEMP_PREFIX, &name),
            std::process::id()
        )));
        match File::options()
            .write(true)
            .create_new(true)
            .open(&temp.path)
        {
            Ok(f) => return Ok((temp, f)),
            // Another process's (an earlier one with this pid, or one on another machine
            // sharing the folder): not ours to remove.
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                temp.keep();
                continue;
            }
            Err(e) => return Err(e),
        }
    }
}

/// `PREFIX` and `name`, kept short enough for a file name (a long name is cut and a hash
/// of the whole added, so that two names never share a temporary).
fn temp_stem(prefix: &str, name: &str) -> String {
    const KEEP: usize = 160;
    if name.len() <= KEEP {
        return format!("{prefix}{name}");
    }
    let mut cut = KEEP;
    while !name.is_char_boundary(cut) {
        cut -= 1;
    }
    format!(
        "{prefix}{}-{}",
        &name[..cut],
        super::identity(name.as_bytes())
    )
}

/// Refuses a `path` that is there but is neither a regular file nor a link (a folder, a
/// FIFO, a device, a socket): a file written in its place would replace it.
fn refuse_special(path: &Path) -> io::Result<()> {
    use std::os::unix::fs::FileTypeExt;
    let Ok(m) = std::fs::symlink_metadata(path) else {
        return Ok(());
    };
    let t = m.file_type();
    let what = if t.is_file() || t.is_symlink() {
        return Ok(());
    } else if t.is_dir() {
        "a folder"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    };
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        format!(
            "{} is {what}, not a file: poromix writes files, and would replace it",
            path.display()
        ),
    ))
}

/// How old a dead process's temporary must be before another command removes it: a
/// process on another machine sharing the folder writes its own now and then.
const STALE_AFTER: std::time::Duration = std::time::Duration::from_secs(60);

/// Whether the process `pid` is alive on this machine.
fn alive(pid: i32) -> bool {
    // SAFETY: kill with signal 0 sends nothing; it only checks that the process exists.
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
}

/// Removes the temporaries of `path` (`.poromix-tmp-NAME-PID-N` beside it) that a killed
/// process left: its PID no longer runs here and the file is older than [`STALE_AFTER`].
fn remove_dead_temporaries(path: &Path) -> io::Result<()> {
    let (parent, name) = split(path)?;
    let stem = format!("{}-", temp_stem(TEMP_PREFIX, &name));
    let Ok(entries) = std::fs::read_dir(&parent) else {
        return Ok(());
    };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = file
            .strip_prefix(&stem)
            .and_then(|rest| rest.split_once('-'))
            .and_then(|(pid, n)| n.parse::<u64>().ok().and(pid.parse::<i32>().ok()))
        else {
            continue;
        };
        let old = entry
            .metadata()
            .ok()
            .filter(|m| m.is_file())
            .and_then(|m| m.modified().ok())
            .and_then(|t| t.elapsed().ok())
            .is_some_and(|age| age > STALE_AFTER);
        if old && pid != std::process::id() as i32 && !alive(pid) {
            remove_any(&entry.path())?;
        }
    }
    Ok(())
}

/// Writes `bytes` to `path` through an exclusive temporary file beside it and a rename
/// (replacing a link there, never writing through it); the temporary is removed on every
/// error. A folder, FIFO, device or socket at `path` is refused, not replaced; the
/// temporaries a killed writer of `path` left are removed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    refuse_special(path)?;
    remove_dead_temporaries(path)?;
    let (temp, mut file) = temp_file_beside(path)?;
    file.write_all(bytes)?;
    file.sync_all()?;
    std::fs::rename(&temp.path, path)?;
    temp.keep();
    sync_dir(&split(path)?.0)
}

/// Writes `bytes` atomically to `path`, or, when something is there already, to the first
/// free `STEM-2.EXT`, `STEM-3.EXT`, … beside it: nothing is ever overwritten. Returns the
/// path written.
pub fn write_atomic_new(path: &Path, bytes: &[u8]) -> io::Result<PathBuf> {
    remove_dead_temporaries(path)?;
    let (temp, mut file) = temp_file_beside(path)?;
    file.write_all(bytes)?;
    file.sync_all()?;
    for candidate in numbered(path) {
        // A hard link fails where anything is (a file, a link), so nothing is replaced.
        match std::fs::hard_link(&temp.path, &candidate) {
            Ok(()) => {
                sync_dir(&split(&candidate)?.0)?;
                return Ok(candidate);
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        "999 files of that name are there already",
    ))
}

/// `path`, then `STEM-2.EXT` … `STEM-999.EXT` beside it.
fn numbered(path: &Path) -> impl Iterator<Item = PathBuf> + '_ {
    let stem = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let ext = path
        .extension()
        .map_or_else(String::new, |e| format!(".{}", e.to_string_lossy()));
    (1..=999).map(move |n| {
        if n == 1 {
            path.to_path_buf()
        } else {
            path.with_file_name(format!("{stem}-{n}{ext}"))
        }
    })
}

/// Removes the stale single-file temporaries (`.poromix-tmp-…` files, not folders) in
/// `dir`, whose lock the caller holds: a killed command's.
pub fn remove_stale_files(dir: &Path, _lock: &Lock) -> io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        if entry.file_name().to_string_lossy().starts_with(TEMP_PREFIX)
            && !entry.file_type()?.is_dir()
        {
            remove_any(&entry.path())?;
        }
    }
    Ok(())
}

/// A new set of files for the folder `target`, written into a fresh sibling folder and
/// committed as a whole ([`Staged::commit`]); dropped without a commit, it is removed and
/// the folder is left as it was.
#[derive(Debug)]
pub struct Staged {
    target: PathBuf,
    parent: PathBuf,
    name: String,
    stage: Temp,
    /// The names of the old folder's entries that are the set's own ([`Staged::owning`]).
    owned: Vec<String>,
}

/// A set is committed by exchanging whole folders, so a target that is this process's
/// working folder (`--out .`) or holds it would leave the shell that started the command
/// in the old, removed folder (an empty `ls` until `cd .`): refused, with what to give
/// instead.
fn refuse_the_working_folder(target: &Path) -> io::Result<()> {
    let (Ok(here), Ok(there)) = (std::env::current_dir(), std::fs::canonicalize(target)) else {
        return Ok(()); // a target that does not exist yet holds nothing
    };
    if here.starts_with(&there) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{} is the folder this command runs in (or holds it), and a run's files are committed by replacing their folder: give --out a folder of its own, e.g. --out {}",
                there.display(),
                target.join("run").display()
            ),
        ));
    }
    Ok(())
}

impl Staged {
    /// An empty set for `target`, whose lock ([`Lock::beside`]) the caller holds. A killed
    /// command's leftovers are dealt with first: its stage is removed and, when it died
    /// between the renames of a commit, the old set put back.
    pub fn create(target: &Path, _lock: &Lock) -> io::Result<Self> {
        let (parent, name) = split(target)?;
        refuse_the_working_folder(&parent.join(&name))?;
        std::fs::create_dir_all(&parent)?;
        recover(&parent, &name)?;
        let stage = Temp::register(parent.join(temp_stem(TEMP_PREFIX, &name)));
        std::fs::create_dir(&stage.path)?;
        Ok(Self {
            target: parent.join(&name),
            parent,
            name,
            stage,
            owned: Vec::new(),
        })
    }

    /// Marks `names` as the set's own: entries of the old folder with these names are
    /// replaced by the new set's or, where the new set has none, dropped with the old set
    /// (a `branches.csv` of an earlier `steady --continue` does not survive a `steady`
    /// without one). Every other entry of the old folder (a user's notes) is carried over.
    pub(crate) fn owning(mut self, names: &[&str]) -> Self {
        self.owned = names.iter().map(|n| n.to_string()).collect();
        self
    }

    /// The folder the set is committed to.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// A new file of the set at `path`, relative to the set's folder (`figures/a.svg`: the
    /// folders on the way are created), created exclusively. A path that is absolute or
    /// climbs out (`..`) is refused.
    pub fn file(&self, path: &str) -> io::Result<File> {
        let relative = Path::new(path);
        if !relative
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)))
        {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("{path}: not a path inside the set"),
            ));
        }
        let full = self.stage.path.join(relative);
        if let Some(dir) = full.parent() {
            std::fs::create_dir_all(dir)?;
        }
        File::options().write(true).create_new(true).open(full)
    }

    /// Writes the file at `path` (relative, as in [`Staged::file`]) of the set.
    pub fn write(&self, path: &str, bytes: &[u8]) -> io::Result<()> {
        self.file(path)?.write_all(bytes)
    }

    /// The stage's own folder: a command's scratch work may go into a folder in it (removed
    /// with the stage if the command dies or is interrupted); the caller removes it before
    /// [`Staged::commit`].
    #[cfg(feature = "cli")]
    pub(crate) fn path(&self) -> &Path {
        &self.stage.path
    }

    /// Puts the set in place of the folder's, keeping the folder's other entries; on an
    /// error the folder is left as it was.
    pub fn commit(self) -> io::Result<()> {
        match self.commit_steps(&mut |_| Ok(()), true) {
            Ok(()) => {
                self.stage.keep();
                Ok(())
            }
            Err(e) => {
                let _ = recover(&self.parent, &self.name);
                Err(e)
            }
        }
    }

    /// The commit, with `step` called before each write, fsync and rename (a test's
    /// simulated death: an error there stops the commit as a kill would, with no cleanup)
    /// and `exchange` false to use the set-aside protocol.
    fn commit_steps(
        &self,
        step: &mut dyn FnMut(&str) -> io::Result<()>,
        exchange: bool,
    ) -> io::Result<()> {
        let stage = &self.stage.path;
        sync_tree(stage, step)?;
        let old = std::fs::symlink_metadata(&self.target);
        if let Ok(m) = &old {
            if m.is_file() {
                return Err(io::Error::new(
                    io::ErrorKind::AlreadyExists,
                    format!("{} is a file, not a folder", self.target.display()),
                ));
            }
            if m.is_dir() {
                self.carry_over(step)?;
            }
        }
        step("fsync the stage")?;
        sync_dir(stage)?;
        match old {
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                step("rename into place")?;
                std::fs::rename(stage, &self.target)?;
                step("fsync the parent")?;
                sync_dir(&self.parent)
            }
            Err(e) => Err(e),
            Ok(_) => {
                step("exchange")?;
                if exchange && exchange_entries(stage, &self.target)? {
                    step("fsync the parent")?;
                    sync_dir(&self.parent)?;
                    // The stage's name now holds the old set.
                    step("remove the old set")?;
                    remove_any(stage)
                } else {
                    let aside = self.parent.join(temp_stem(OLD_PREFIX, &self.name));
                    step("set the old set aside")?;
                    std::fs::rename(&self.target, &aside)?;
                    step("rename into place")?;
                    std::fs::rename(stage, &self.target)?;
                    step("fsync the parent")?;
                    sync_dir(&self.parent)?;
                    step("remove the old set")?;
                    remove_any(&aside)
                }
            }
        }
    }

    /// Links the old folder's entries that the new set does not replace and does not own
    /// into the stage (links are copied as links, not followed); any other folder inside is
    /// refused, since it could not be carried over atomically.
    fn carry_over(&self, step: &mut dyn FnMut(&str) -> io::Result<()>) -> io::Result<()> {
        for entry in std::fs::read_dir(&self.target)? {
            let entry = entry?;
            let name = entry.file_name();
            let text = name.to_string_lossy();
            let into = self.stage.path.join(&name);
            if std::fs::symlink_metadata(&into).is_ok()
                || is_leftover(&text)
                || self.owned.iter().any(|o| *o == text)
            {
                continue;
            }
            let kind = entry.file_type()?;
            step("carry an entry over")?;
            if kind.is_dir() {
                return Err(io::Error::new(
                    io::ErrorKind::DirectoryNotEmpty,
                    format!(
                        "{} holds the folder {text}, which is not poromix's: this output's files are committed by swapping the whole folder, and a folder inside it cannot be carried over; move {text} out or choose another output folder",
                        self.target.display()
                    ),
                ));
            } else if kind.is_symlink() {
                #[cfg(unix)]
                std::os::unix::fs::symlink(std::fs::read_link(entry.path())?, &into)?;
            } else {
                std::fs::hard_link(entry.path(), &into)
                    .or_else(|_| std::fs::copy(entry.path(), &into).map(drop))?;
            }
        }
        Ok(())
    }
}

/// Fsyncs every file and folder inside `dir` (the folders after what they hold), calling
/// `step` before each ([`Staged::commit_steps`]).
fn sync_tree(dir: &Path, step: &mut dyn FnMut(&str) -> io::Result<()>) -> io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        if entry.file_type()?.is_dir() {
            sync_tree(&entry.path(), step)?;
            step("fsync a folder")?;
            sync_dir(&entry.path())?;
        } else {
            step("fsync a file")?;
            File::open(entry.path())?.sync_all()?;
        }
    }
    Ok(())
}

/// The entries of an old run folder that are not carried over: the lock and the
/// temporaries earlier versions kept inside it (`.probe.csv.XXXXXX.tmp`).
fn is_leftover(name: &str) -> bool {
    name == LOCK_FILE
        || RUN_SET
            .iter()
            .any(|f| name.starts_with(&format!(".{f}.")) && name.ends_with(".tmp"))
}

/// What a command killed during a commit of `parent/name` left: its stage is removed, and
/// the old set, if it was set aside and the new one is not in place, is put back.
fn recover(parent: &Path, name: &str) -> io::Result<()> {
    remove_any(&parent.join(temp_stem(TEMP_PREFIX, name)))?;
    let aside = parent.join(temp_stem(OLD_PREFIX, name));
    if std::fs::symlink_metadata(&aside).is_ok() {
        let target = parent.join(name);
        match std::fs::symlink_metadata(&target) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => std::fs::rename(&aside, &target)?,
            _ => remove_any(&aside)?,
        }
        sync_dir(parent)?;
    }
    Ok(())
}

/// Swaps two entries in one step; false where the file system cannot.
#[cfg(target_os = "linux")]
fn exchange_entries(a: &Path, b: &Path) -> io::Result<bool> {
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| {
        std::ffi::CString::new(p.as_os_str().as_bytes())
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))
    };
    let (a, b) = (c(a)?, c(b)?);
    // SAFETY: two valid NUL-terminated paths that outlive the call; renameat2 reads them.
    let rc = unsafe {
        libc::syscall(
            libc::SYS_renameat2,
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if rc == 0 {
        return Ok(true);
    }
    let e = io::Error::last_os_error();
    match e.raw_os_error() {
        Some(libc::EINVAL | libc::ENOSYS | libc::EOPNOTSUPP) => Ok(false),
        _ => Err(e),
    }
}

/// Swaps two entries in one step; false where the file system cannot.
#[cfg(not(target_os = "linux"))]
fn exchange_entries(_: &Path, _: &Path) -> io::Result<bool> {
    Ok(false)
}

/// A new folder `dir/BASE`, or the first free `BASE-2`, `BASE-3`, … (nothing is ever
/// overwritten), locked and staged: fill it and [`Staged::commit`] it. A candidate whose
/// lock another process holds (it is saving there now) is refused with that error.
pub fn new_folder(dir: &Path, base: &str) -> io::Result<(Lock, Staged)> {
    for n in 1..=999 {
        let name = if n == 1 {
            base.to_string()
        } else {
            format!("{base}-{n}")
        };
        let target = dir.join(name);
        let lock = Lock::beside(&target)?;
        if std::fs::symlink_metadata(&target).is_err() {
            let staged = Staged::create(&target, &lock)?;
            return Ok((lock, staged));
        }
    }
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        "999 folders of that name are there already",
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::artifacts::names::{PROBE_CSV, SUMMARY_JSON};
    use std::collections::BTreeMap;

    /// The files of `dir`, at every depth, by their path in it (`figures/a.svg`), and what
    /// they hold (nothing when it is not there).
    fn set(dir: &Path) -> Option<BTreeMap<String, String>> {
        fn walk(dir: &Path, prefix: &str, into: &mut BTreeMap<String, String>) {
            for e in std::fs::read_dir(dir).unwrap() {
                let e = e.unwrap();
                let name = format!("{prefix}{}", e.file_name().into_string().unwrap());
                if e.file_type().unwrap().is_dir() {
                    walk(&e.path(), &format!("{name}/"), into);
                } else {
                    into.insert(name, std::fs::read_to_string(e.path()).unwrap());
                }
            }
        }
        std::fs::read_dir(dir).ok()?;
        let mut files = BTreeMap::new();
        walk(dir, "", &mut files);
        Some(files)
    }

    fn hidden(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.starts_with(TEMP_PREFIX) || n.starts_with(OLD_PREFIX))
            .collect()
    }

    /// A commit killed before each of its steps in turn leaves the folder with the old
    /// complete set or the new complete set, as read at once and after the next command's
    /// recovery, which leaves no temporary behind; both protocols, exchange and set-aside.
    /// The set holds a folder (as `reproduce`'s `figures/` and `runs/`), the user's notes
    /// are carried over, and a file the set owns but the new one lacks goes with the old set.
    #[test]
    fn a_commit_killed_at_any_step_leaves_the_old_or_the_new_set() {
        const SET: [&str; 5] = [
            PROBE_CSV,
            SUMMARY_JSON,
            "figures/a.svg",
            "figures/b.svg",
            "runs/x/summary.json",
        ];
        let files = |tag: &str| -> BTreeMap<String, String> {
            SET.iter()
                .map(|f| (f.to_string(), format!("{tag} {f}")))
                .chain([("notes.txt".to_string(), "mine".to_string())])
                .collect()
        };
        let mut old = files("old");
        old.insert("branches.csv".into(), "old, owned".into());
        let new = files("new");
        for exchange in [true, false] {
            let (mut saw_old, mut saw_new) = (false, false);
            for k in 0.. {
                let tmp = tempfile::tempdir().unwrap();
                let target = tmp.path().join("run");
                for (f, text) in &old {
                    let path = target.join(f);
                    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
                    std::fs::write(path, text).unwrap();
                }
                let lock = Lock::beside(&target).unwrap();
                let staged = Staged::create(&target, &lock).unwrap().owning(&[
                    "branches.csv",
                    "figures",
                    "runs",
                ]);
                for f in SET {
                    staged.write(f, new[f].as_bytes()).unwrap();
                }
                let mut steps = 0;
                let result = staged.commit_steps(
                    &mut |_| {
                        steps += 1;
                        if steps > k {
                            Err(io::Error::other("killed"))
                        } else {
                            Ok(())
                        }
                    },
                    exchange,
                );
                // Killed: no destructor runs.
                std::mem::forget(staged);
                drop(lock);
                let now = set(&target);
                if now.is_none() {
                    // Only between the renames of the set-aside protocol.
                    assert!(!exchange, "step {k}: no folder");
                    assert_eq!(
                        set(&tmp.path().join(temp_stem(OLD_PREFIX, "run"))),
                        Some(old.clone())
                    );
                } else {
                    assert!(
                        now == Some(old.clone()) || now == Some(new.clone()),
                        "step {k}: {now:?}"
                    );
                }
                // The next command into the folder.
                let lock = Lock::beside(&target).unwrap();
                drop(Staged::create(&target, &lock).unwrap());
                let after = set(&target).unwrap();
                assert!(after == old || after == new, "step {k}: {after:?}");
                assert_eq!(hidden(tmp.path()), Vec::<String>::new(), "step {k}");
                saw_old |= after == old;
                saw_new |= after == new;
                if result.is_ok() {
                    assert_eq!(after, new);
                    break;
                }
            }
            assert!(saw_old && saw_new, "exchange {exchange}");
        }
    }

    #[test]
    fn a_dropped_set_leaves_the_folder_as_it_was_and_no_temporary() {
        let tmp = tempfile::tempdir().unwrap();
        let target = tmp.path().join("run");
        let lock = Lock::beside(&target).unwrap();
        let staged = Staged::create(&target, &lock).unwrap();
        staged.write(PROBE_CSV, b"x").unwrap();
        assert_eq!(hidden(tmp.path()).len(), 1);
        drop(staged);
        assert!(!target.exists());
        assert_eq!(hidden(tmp.path()), Vec::<String>::new());
    }

    #[cfg(unix)]
    #[test]
    fn links_planted_in_an_output_folder_are_never_followed() {
        let tmp = tempfile::tempdir().unwrap();
        let (precious, target) = super::super::planted(tmp.path(), "run", SUMMARY_JSON);
        std::os::unix::fs::symlink(&precious, target.join("link")).unwrap();
        // Where the stage goes, a link to a folder.
        let elsewhere = tmp.path().join("elsewhere");
        std::fs::create_dir(&elsewhere).unwrap();
        std::os::unix::fs::symlink(&elsewhere, tmp.path().join(temp_stem(TEMP_PREFIX, "run")))
            .unwrap();
        let lock = Lock::beside(&target).unwrap();
        let staged = Staged::create(&target, &lock).unwrap();
        staged.write(SUMMARY_JSON, b"{}").unwrap();
        staged.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&precious).unwrap(), "keep");
        assert_eq!(std::fs::read_dir(&elsewhere).unwrap().count(), 0);
        assert_eq!(
            std::fs::read_to_string(target.join(SUMMARY_JSON)).unwrap(),
            "{}"
        );
        // The user's link is carried over as a link.
        assert!(
            std::fs::symlink_metadata(target.join("link"))
                .unwrap()
                .is_symlink()
        );
        // A run folder that is a planted link is replaced, not written through.
        let inner = tmp.path().join("inner");
        std::os::unix::fs::symlink(&elsewhere, &inner).unwrap();
        let lock = Lock::beside(&inner).unwrap();
        let staged = Staged::create(&inner, &lock).unwrap();
        staged.write(PROBE_CSV, b"p").unwrap();
        staged.commit().unwrap();
        assert!(std::fs::symlink_metadata(&inner).unwrap().is_dir());
        assert_eq!(std::fs::read_dir(&elsewhere).unwrap().count(), 0);
        // A single file written over a planted link replaces the link.
        let file = tmp.path().join("index.csv");
        std::os::unix::fs::symlink(&precious, &file).unwrap();
        write_atomic(&file, b"rows").unwrap();
        assert_eq!(std::fs::read_to_string(&precious).unwrap(), "keep");
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "rows");
    }

    #[test]
    fn new_folders_and_files_never_overwrite() {
        let tmp = tempfile::tempdir().unwrap();
        for want in ["x-step5", "x-step5-2"] {
            let (_lock, staged) = new_folder(tmp.path(), "x-step5").unwrap();
            assert_eq!(staged.target(), tmp.path().join(want));
            staged.write(PROBE_CSV, want.as_bytes()).unwrap();
            staged.commit().unwrap();
        }
        assert_eq!(
            std::fs::read_to_string(tmp.path().join("x-step5/probe.csv")).unwrap(),
            "x-step5"
        );
        // A save in progress there (its lock held) is refused, not mixed into.
        let _busy = Lock::beside(&tmp.path().join("x-step5-3")).unwrap();
        let e = new_folder(tmp.path(), "x-step5").unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::ResourceBusy);
        let a = write_atomic_new(&tmp.path().join("p.toml"), b"1").unwrap();
        let b = write_atomic_new(&tmp.path().join("p.toml"), b"2").unwrap();
        assert_eq!(b, tmp.path().join("p-2.toml"));
        assert_eq!(std::fs::read_to_string(a).unwrap(), "1");
        assert_eq!(hidden(tmp.path()), Vec::<String>::new());
    }

    #[test]
    fn a_run_folder_holding_a_folder_is_refused_and_left_alone() {
        let tmp = tempfile::tempdir().unwrap();
        let target = tmp.path().join("run");
        std::fs::create_dir_all(target.join("sub")).unwrap();
        std::fs::write(target.join(PROBE_CSV), "old").unwrap();
        let lock = Lock::beside(&target).unwrap();
        let staged = Staged::create(&target, &lock).unwrap();
        staged.write(PROBE_CSV, b"new").unwrap();
        let e = staged.commit().unwrap_err();
        assert!(e.to_string().contains("holds the folder sub"), "{e}");
        assert_eq!(
            std::fs::read_to_string(target.join(PROBE_CSV)).unwrap(),
            "old"
        );
        assert_eq!(hidden(tmp.path()), Vec::<String>::new());
    }

    #[test]
    fn a_set_path_that_climbs_out_is_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let target = tmp.path().join("run");
        let lock = Lock::beside(&target).unwrap();
        let staged = Staged::create(&target, &lock).unwrap();
        for bad in ["../x", "/etc/x", "a/../../x"] {
            let e = staged.write(bad, b"x").unwrap_err();
            assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "{bad}");
        }
        assert!(!tmp.path().join("x").exists());
        staged.write("a/b/c.txt", b"deep").unwrap();
        staged.commit().unwrap();
        assert_eq!(
            std::fs::read_to_string(target.join("a/b/c.txt")).unwrap(),
            "deep"
        );
    }

    #[test]
    fn stale_single_file_temporaries_are_removed_by_the_next_command() {
        let tmp = tempfile::tempdir().unwrap();
        let stale = tmp.path().join(format!("{TEMP_PREFIX}index.csv-1-0"));
        std::fs::write(&stale, "half").unwrap();
        let lock = Lock::inside(tmp.path()).unwrap();
        remove_stale_files(tmp.path(), &lock).unwrap();
        assert!(!stale.exists());
    }
}
