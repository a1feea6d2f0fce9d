//! Studies of whole runs, headless: the run driver with its recorders ([`runner`]), the
//! probe series and field frames of a run ([`series`]), a run's headline [`outcomes`], the
//! paper's claims checked on the sixteen scenarios ([`claims`]), the run's files, written
//! atomically ([`output`]), sweeps over a few keys' values ([`sweep`]), observed orders of
//! convergence ([`converge`]) and the visco-elastic comparison ([`viscosity`]). Needs no
//! terminal and no command line. The statistics of many runs are in [`crate::stats`], the
//! steady states in [`crate::analysis`], the reports in [`crate::report`].

pub mod claims;
pub mod converge;
pub mod outcomes;
pub mod output;
pub mod plan;
pub mod runner;
pub mod series;
pub mod statements;
pub mod sweep;
pub mod viscosity;

/// Runs `f` on every item with `threads` workers (a rayon pool of its own, each item a task
/// of its own); results in input order (the pool of every [`plan::Plan`]). Without a pool
/// (no thread can be started) the items are run on this thread.
pub fn parallel_map<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    f: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.min(items.len()).max(1))
        .build();
    match pool {
        Ok(pool) => pool.install(|| items.par_iter().with_max_len(1).map(&f).collect()),
        Err(_) => items.iter().map(f).collect(),
    }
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
