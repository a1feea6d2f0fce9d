//! `poromix fit` on synthetic data from known parameters (a short preset: 10 days, N = 25):
//! the estimate lies within 2 standard errors of the truth, the 95 % interval covers the
//! truth in 34 to 40 of 40 noise seeds, a correlated pair is warned of, and a fit whose
//! runs stop gives no result.

use super::common::poromix;
use std::path::Path;

/// The short preset: the default at 10 days on 25 elements.
const SHORT: [&str; 4] = ["--set", "time.end_days=10", "--set", "domain.elements=25"];

/// The truth: the default preset's k_g.
const TRUTH: f64 = 1e-5;

/// A run of the short preset at the truth, its probe's cells (φ_n + φ_v + φ_q) on days
/// 2, 4, 6, 8, 10.
fn true_cells(dir: &Path) -> Vec<(f64, f64)> {
    let out = poromix()
        .current_dir(dir)
        .args(["run", "default", "--out", "truth"])
        .args(SHORT)
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = std::fs::read_to_string(dir.join("truth/probe.csv")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').take(4).map(|v| v.parse().unwrap()).collect())
        .collect();
    [2.0, 4.0, 6.0, 8.0, 10.0]
        .iter()
        .map(|&day| {
            let r = rows
                .iter()
                .find(|r| (r[0] - day).abs() < 1e-9)
                .expect("a step on the day");
            (day, r[1] + r[2] + r[3])
        })
        .collect()
}

/// splitmix64: a seeded stream of 64-bit numbers.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A standard normal number (Box–Muller).
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.next().max(1e-300), self.next());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// The data file of `cells` with 5 % Gaussian noise of `seed`, σ = 5 % of the truth.
fn noisy(cells: &[(f64, f64)], seed: u64) -> String {
    let mut rng = Rng(seed);
    let mut s = String::from("day,where,quantity,value,sigma\n");
    for &(day, v) in cells {
        let value = v * (1.0 + 0.05 * rng.normal());
        s.push_str(&format!(
            "{day},probe,phi_n+phi_v+phi_q,{value:e},{:e}\n",
            0.05 * v
        ));
    }
    s
}

/// Fits k_g (from 2e-5, log, in [2e-6, 5e-5]) to `data` in `dir/NAME`; fit.json.
fn fit_kg(dir: &Path, name: &str, data: &str) -> serde_json::Value {
    std::fs::write(dir.join(format!("{name}.csv")), data).unwrap();
    let out = poromix()
        .current_dir(dir)
        .args(["fit", "default", "--data", &format!("{name}.csv")])
        .args(["--free", "cells.k_g=2e-6:5e-5:log", "--out", name])
        .args(SHORT)
        .args(["--set", "cells.k_g=2e-5"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(dir.join(name).join("fit.json")).unwrap())
        .unwrap()
}

#[test]
fn a_fit_recovers_a_known_rate_within_two_standard_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let cells = true_cells(d);
    let fit = fit_kg(d, "one", &noisy(&cells, 1));
    let est = fit["fit"]["estimate"][0].as_f64().unwrap();
    let se = fit["fit"]["standard_error"][0].as_f64().unwrap();
    assert!(fit["fit"]["converged"].as_bool().unwrap());
    // In log₁₀, as the key is searched and reported.
    let z = (est.log10() - TRUTH.log10()) / se;
    assert!(
        z.abs() <= 2.0,
        "estimate {est:e}, SE {se:e} (log₁₀): {z} SE from the truth"
    );
    assert_eq!(fit["residuals"].as_array().unwrap().len(), 5);
    assert_eq!(fit["fit"]["dof"].as_u64(), Some(4));
    for f in ["FIT.md", "fit.svg", "best/probe.csv", "best/summary.json"] {
        assert!(d.join("one").join(f).is_file(), "{f}");
    }
    let md = std::fs::read_to_string(d.join("one/FIT.md")).unwrap();
    assert!(md.contains("| `cells.k_g` |") && md.contains("## Residuals"));
    let svg = std::fs::read_to_string(d.join("one/fit.svg")).unwrap();
    assert_eq!(
        svg.matches("<circle").count(),
        5 + 1,
        "the data and their legend entry"
    );
}

#[test]
fn over_40_noise_seeds_the_interval_covers_the_truth_34_to_40_times() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let cells = true_cells(d);
    let covered = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|s| {
        for half in 0..2u64 {
            let (cells, covered) = (&cells, &covered);
            s.spawn(move || {
                for seed in (half * 20)..(half * 20 + 20) {
                    let fit = fit_kg(d, &format!("s{seed}"), &noisy(cells, 100 + seed));
                    let (lo, hi) = (
                        fit["fit"]["interval"][0][0].as_f64().unwrap(),
                        fit["fit"]["interval"][0][1].as_f64().unwrap(),
                    );
                    if lo <= TRUTH && TRUTH <= hi {
                        covered.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    }
                }
            });
        }
    });
    let covered = covered.into_inner();
    eprintln!("the 95 % interval covered the truth in {covered} of 40 seeds");
    assert!((34..=40).contains(&covered), "covered in {covered} of 40");
}

#[test]
fn a_correlated_pair_is_warned_and_a_stopping_run_gives_no_result() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let cells = true_cells(d);
    std::fs::write(d.join("cells.csv"), noisy(&cells, 7)).unwrap();
    // Growth and apoptosis: the cells see their difference.
    let out = poromix()
        .current_dir(d)
        .args(["fit", "default", "--data", "cells.csv", "--out", "pair"])
        .args(["--free", "cells.k_g=2e-6:5e-5:log"])
        .args(["--free", "cells.k_apo=1e-8:1e-5:log"])
        .args(SHORT)
        .output()
        .unwrap();
    assert!(out.status.success());
    let said = String::from_utf8(out.stdout).unwrap();
    assert!(
        said.contains("warning: cells.k_g and cells.k_apo are correlated (r = 0.9"),
        "{said}"
    );
    let fit: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("pair/fit.json")).unwrap()).unwrap();
    let warnings = fit["warnings"].as_array().unwrap();
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().unwrap().contains("are correlated")),
        "{warnings:?}"
    );

    // Small strain on perfused IC1 stops within hours (MODEL.md §8): no result, nothing
    // written, the solver's exit code.
    std::fs::write(
        d.join("early.csv"),
        "day,where,quantity,value,sigma\n0.5,probe,phi_n,0.005,0.001\n",
    )
    .unwrap();
    let out = poromix()
        .current_dir(d)
        .args([
            "fit",
            "perfused-ic1-kg1-csat",
            "--data",
            "early.csv",
            "--out",
            "stops",
        ])
        .args(["--free", "cells.k_g=2e-6:5e-5:log"])
        .args([
            "--set",
            "mechanics.kinematics=small",
            "--set",
            "time.end_days=1",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("the fit stopped, no result") && err.contains("the run stopped"),
        "{err}"
    );
    assert!(!d.join("stops").exists());

    // Bad input: a day after the end, a whole-number key, a key twice.
    let short_5 = ["--set", "time.end_days=5", "--set", "domain.elements=25"];
    for (extra, says) in [
        (&short_5[..], "day 6 is after the run's end"),
        (
            &["--free", "domain.elements=10:50"][..],
            "is a whole number",
        ),
        (&["--free", "cells.k_g=1e-6:1e-4"][..], "is free twice"),
    ] {
        // The short preset, but for the case that shortens it further.
        let sets = if extra[0] == "--set" {
            &[][..]
        } else {
            &SHORT[..]
        };
        let out = poromix()
            .current_dir(d)
            .args(["fit", "default", "--data", "cells.csv", "--out", "bad"])
            .args(["--free", "cells.k_g=2e-6:5e-5:log"])
            .args(sets)
            .args(extra)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(says), "{extra:?}: {err}");
    }
}
