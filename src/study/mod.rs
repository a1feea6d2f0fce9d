//! Studies of whole runs, headless: the run driver with its recorders ([`runner`]), the
//! probe series and field frames of a run ([`series`]), a run's headline [`outcomes`], the
//! paper's claims checked on the sixteen scenarios ([`claims`]), the run's files, written
//! atomically ([`output`]), sweeps over a few keys' values ([`sweep`]), observed orders of
//! convergence ([`converge`]) and the visco-elastic comparison ([`viscosity`]). Needs no
//! terminal and no command line. The statistics of many runs are in [`crate::stats`], the
//! steady states in [`crate::analysis`], the reports in [`crate::report`].

pub mod claims;
pub mod converge;
pub mod measured;
pub mod outcomes;
pub mod output;
pub mod plan;
pub mod runner;
pub mod series;
pub mod statements;
pub mod sweep;
pub mod viscosity;

/// Runs `f` on every item with `threads` workers (a rayon pool of its own); results in input
/// order (the pool of every [`plan::Plan`]). Each worker takes the next item not yet taken,
/// in input order, so a plan's runs start in its order and the last ones to start are its
/// last (rayon's splitting of an indexed iterator in halves would start the second half
/// first on one worker, leaving the longest runs of a sweep's end to one thread). Without a
/// pool (no thread can be started) the items are run on this thread.
pub fn parallel_map<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    f: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    use std::sync::Mutex;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let workers = threads.min(items.len()).max(1);
    let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(workers).build() else {
        return items.iter().map(f).collect();
    };
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<R>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    pool.scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|_| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = items.get(i) else { break };
                    let r = f(item);
                    if let Ok(mut guard) = results.lock() {
                        guard[i] = Some(r);
                    }
                }
            });
        }
    });
    results
        .into_inner()
        .unwrap_or_default()
        .into_iter()
        .flatten()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_map_keeps_order() {
        let v: Vec<usize> = (0..20).collect();
        assert_eq!(
            parallel_map(&v, 3, |x| x * 2),
            (0..20).map(|x| x * 2).collect::<Vec<_>>()
        );
        assert!(parallel_map(&Vec::<usize>::new(), 2, |x| *x).is_empty());
    }
}
