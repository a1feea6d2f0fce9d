//! A plan: the list of runs a batch command makes, and how it makes them. Every command
//! that makes many runs goes through one: a sweep ([`crate::study::sweep`]), a sensitivity
//! study ([`crate::stats::runs`]), `reproduce`'s scenarios and viscosities
//! ([`crate::report::reproduction::Reproduction`], [`crate::study::viscosity`]) and the
//! refinements of `converge` ([`crate::study::converge`]).
//!
//! A [`Plan`] owns
//!
//! - its runs, in order (each whatever describes one: a folder and its parameters, a row of
//!   a design, a preset), and the job that makes one, given to [`Plan::map`] or
//!   [`Plan::execute`];
//! - the number of worker threads, a pool of which makes the runs in parallel (results in
//!   plan order whatever order they finish in);
//! - the lock of the folder it writes ([`Plan::with_lock`]), held as long as the plan, so
//!   that a report written after its runs ([`Plan::lock`]) is under the same lock;
//! - its journal ([`Plan::resume`]): the file a row is appended to as each run ends, whose
//!   rows a killed command left say which runs are done ([`Plan::retain`] drops them), so
//!   that the command resumes with the runs it had not finished.

use crate::artifacts::journal::{Journal, JournalError, Layout};
use crate::artifacts::lock::Lock;
use crate::study::runner::StudyError;
use csv::ByteRecord;
use std::path::Path;

/// A list of runs, the threads that make them, the lock of the folder they write and the
/// journal of the runs done.
#[derive(Debug)]
pub struct Plan<R> {
    runs: Vec<R>,
    threads: usize,
    lock: Option<Lock>,
    journal: Option<Journal>,
}

/// What a run of a journaled plan hands back ([`Plan::execute`]): its result, and the row
/// the plan appends to its journal (with its newline) once the run is done.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry<T> {
    /// The run's result.
    pub value: T,
    /// Its journal row.
    pub line: Vec<u8>,
}

impl<R: Sync> Plan<R> {
    /// The plan of `runs` on `threads` workers (at least one), without a lock or a journal.
    pub fn new(runs: Vec<R>, threads: usize) -> Self {
        Self {
            runs,
            threads: threads.max(1),
            lock: None,
            journal: None,
        }
    }

    /// The plan holding `lock` (the lock of the folder it writes) as long as it lives.
    pub fn with_lock(self, lock: Lock) -> Self {
        Self {
            lock: Some(lock),
            ..self
        }
    }

    /// Opens the journal at `path` (creating it with its header, [`Journal::open`]) as this
    /// plan's: [`Plan::execute`] appends each run's row to it. The rows there already (a
    /// killed command's) are returned, for [`Plan::retain`] to drop the runs they list.
    pub fn resume(
        self,
        path: &Path,
        layout: &Layout,
    ) -> Result<(Self, Vec<ByteRecord>), JournalError> {
        let (journal, records) = Journal::open(path, layout)?;
        let plan = Self {
            journal: Some(journal),
            ..self
        };
        Ok((plan, records))
    }

    /// The plan of only the runs `keep` keeps (those not done yet), in their order.
    pub fn retain(mut self, keep: impl Fn(&R) -> bool) -> Self {
        self.runs.retain(|r| keep(r));
        self
    }

    /// The runs to make, in order.
    pub fn runs(&self) -> &[R] {
        &self.runs
    }

    /// The worker threads.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// The lock it holds, if any.
    pub fn lock(&self) -> Option<&Lock> {
        self.lock.as_ref()
    }

    /// Makes every run with `job` on the plan's threads; the results in plan order.
    pub fn map<T: Send>(&self, job: impl Fn(&R) -> T + Sync) -> Vec<T> {
        crate::study::parallel_map(&self.runs, self.threads, job)
    }

    /// Makes every run with `job` on the plan's threads, appending each one's row to the
    /// journal (when the plan has one) as soon as it is done, then handing its value to
    /// `then`, which returns what is kept of it; those in plan order, or the first run's
    /// error in plan order (every run is made even so, and the rows of those that succeeded
    /// are in the journal).
    pub fn execute<T, U: Send, E: Send + From<StudyError>>(
        &self,
        job: impl Fn(&R) -> Result<Entry<T>, E> + Sync,
        then: impl Fn(&R, T) -> U + Sync,
    ) -> Result<Vec<U>, E> {
        self.map(|run| {
            let entry = job(run)?;
            if let Some(journal) = &self.journal {
                journal
                    .append(&entry.line)
                    .map_err(|e| StudyError::io(journal.path(), e))?;
            }
            Ok(then(run, entry.value))
        })
        .into_iter()
        .collect()
    }
}
