//! Unit tests of the study: design, rows, indices and report together.

use super::design::{DESIGN_VERSION, Design, Method, parse_factor};
use super::indices::{indices, indices_csv, indices2_csv, sample_variance};
use super::samples::Samples;
use crate::model::Params;
use crate::report::sensitivity::{chart_svg, chart2_svg, markdown};
use crate::study::outcomes::{OUTCOMES, Outcomes};
use std::io::Read as _;

fn design(method: Method, samples: usize) -> Design {
    Design {
        version: DESIGN_VERSION,
        target: "static-ic1-kg1-csat".into(),
        preset: "static-ic1-kg1-csat".into(),
        sets: vec![],
        base: Params::default(),
        factors: vec![
            parse_factor("cells.k_g=1e-7:1e-5:log", &Params::default()).unwrap(),
            parse_factor("cells.beta=5e-6:2e-5", &Params::default()).unwrap(),
        ],
        method,
        second_order: false,
        samples,
        seed: 7,
        outcome_days: Vec::new(),
    }
}

#[test]
fn factors_are_checked_against_the_schema() {
    let p = Params::default();
    let f = parse_factor("cells.k_g=1e-7:1e-5:log", &p).unwrap();
    assert!((f.value(0.5) - 1e-6).abs() < 1e-18);
    assert_eq!(f.value(0.0), 1e-7);
    let lin = parse_factor("cells.beta = 1:3:lin", &p).unwrap();
    assert_eq!(lin.value(0.25), 1.5);
    for (bad, says) in [
        ("cells.k_gg=1:2", "`cells.k_g`"),
        ("cells.k_g=2:1", "must be below"),
        ("cells.k_g=0:1:log", "LO > 0"),
        ("cells.k_g=1:2:exp", "unknown spacing"),
        ("cells.k_g=x:2", "not a finite number"),
        ("cells.k_g", "expected KEY=LO:HI"),
        ("initial.a_n=0.5:1.5", "out of range"),
        ("mechanics.growth_law=1:2", "named option"),
        ("initial.a_n=0.1:0.999", "with the other parameters"),
        // Sweep's forms, a list and a count of values, are named as sweep's.
        ("cells.k_g=1e-7,1e-5", "sweep's forms"),
        ("cells.k_g=1e-7:1e-5:5:log", "sweep's forms"),
    ] {
        let e = parse_factor(bad, &p).unwrap_err().to_string();
        assert!(e.contains(says), "{bad}: {e}");
        assert!(e.starts_with(&format!("--vary {bad}")), "{e}");
    }
}

#[test]
fn design_rows_slices_and_values() {
    let d = design(Method::Sobol, 10);
    assert_eq!(d.rows(), 40);
    let points = d.points();
    assert_eq!(points.len(), 40);
    let mut covered = Vec::new();
    for i in 1..=3 {
        let r = d.slice_rows(i, 3);
        assert_eq!(r.start % d.block(), 0);
        covered.extend(r);
    }
    assert_eq!(covered, (0..40).collect::<Vec<_>>());
    let v = d.values(&points[0]);
    let p = d.params(&points[0]).unwrap();
    assert_eq!(v, vec![p.cells.k_g, p.cells.beta]);
    assert!((1e-7..=1e-5).contains(&v[0]) && (5e-6..=2e-5).contains(&v[1]));
    let m = design(Method::Morris, 4);
    assert_eq!(m.rows(), 12);
    assert_eq!(m.points().len(), 12);
    // design.json keeps every bit.
    let json = serde_json::to_string(&d).unwrap();
    let back: Design = serde_json::from_str(&json).unwrap();
    assert_eq!(back, d);
    assert_eq!(back.points(), points);
}

#[test]
fn samples_survive_a_killed_write_and_merge() {
    let d = design(Method::Sobol, 2);
    let id = d.identity();
    let points = d.points();
    let at = |run: usize| d.values(&points[run]);
    let mut o = Outcomes::from_values([0.5; OUTCOMES.len()], 0.0);
    o.completed = 1.0;
    o.anisotropy_onset_days = f64::NAN;
    o.t_days = 30.0;
    let mut text = format!("{}\n", d.header());
    text.push_str(&d.row(0, &at(0), &o, &[], None, &id));
    text.push_str(&d.row(
        3,
        &at(3),
        &Outcomes::not_run(),
        &[],
        Some("solver stopped, at x"),
        &id,
    ));
    let cut = d.row(5, &at(5), &o, &[], None, &id);
    text.push_str(&cut[..cut.len() / 2]);
    let s = Samples::read(&d, text.as_bytes()).unwrap();
    assert_eq!(s.rows.keys().copied().collect::<Vec<_>>(), vec![0, 3]);
    assert!(s.rows[&0].anisotropy_onset_days.is_nan());
    assert_eq!(s.rows[&0].phi_n, 0.5);
    assert!(!s.rows[&3].completed());
    assert_eq!(s.missing(&d).len(), 6);
    // (NaN ≠ NaN: compare the rows' text.)
    assert_eq!(
        Samples::read(&d, s.to_csv(&d).as_bytes()).unwrap().lines,
        s.lines
    );
    let one = format!("{}\n{}", d.header(), d.row(1, &at(1), &o, &[], None, &id));
    let mut other = Samples::read(&d, one.as_bytes()).unwrap();
    let mut merged = s.clone();
    merged.merge(other.clone()).unwrap();
    assert_eq!(merged.rows.len(), 3);
    other.lines.insert(0, "0,changed\n".into());
    assert!(merged.merge(other).is_err());
    assert!(Samples::read(&d, "run,other\n".as_bytes()).is_err());
    // A row whose factor's value was changed on disk is not the design's: it is done again.
    let row = d.row(2, &at(2), &o, &[], None, &id);
    let value = row.split(',').nth(1).unwrap().to_string();
    for changed in [format!("{value}zzz"), format!("{}", at(2)[0] * 1.000_001)] {
        let text = format!("{}\n{}", d.header(), row.replacen(&value, &changed, 1));
        let s = Samples::read(&d, text.as_bytes()).unwrap();
        assert!(s.rows.is_empty(), "{changed}: kept");
        assert_eq!(s.missing(&d).len(), d.rows());
    }
}

/// A file cut inside a multi-byte character keeps its complete rows; a row of another
/// study (another seed) is refused, saying so; a file that is no samples file (one
/// endless line, as /dev/zero) is refused after one row's bytes.
#[test]
fn samples_of_another_study_or_no_study_are_refused() {
    let d = design(Method::Sobol, 2);
    let id = d.identity();
    let o = Outcomes::not_run();
    let points = d.points();
    let mut text = format!("{}\n", d.header());
    text.push_str(&d.row(0, &d.values(&points[0]), &o, &[], Some("stopped at φ"), &id));
    let cut = d.row(1, &d.values(&points[1]), &o, &[], Some("stopped at φ"), &id);
    text.push_str(&cut);
    let bytes = text.as_bytes();
    // Cut inside the two bytes of the last φ.
    let cut_at = bytes.len() - cut.len() + cut.find('φ').unwrap() + 1;
    let s = Samples::read(&d, &bytes[..cut_at]).unwrap();
    assert_eq!(s.rows.keys().copied().collect::<Vec<_>>(), vec![0]);
    let mut other = d.clone();
    other.seed += 1;
    assert_ne!(other.identity(), id);
    let e = Samples::read(&other, bytes).unwrap_err();
    assert!(e.0.contains(&format!("is of study {id}")), "{e}");
    let zeros = std::io::repeat(0).take(1 << 40);
    let e = Samples::read(&d, zeros).unwrap_err();
    assert!(e.0.contains("not a samples file"), "{e}");
    #[cfg(unix)]
    {
        let zero = std::fs::File::open("/dev/zero").unwrap();
        assert!(Samples::read(&d, zero).is_err());
    }
}

/// A tampered design.json is refused before anything is allocated: a huge or too small
/// `samples`, an unknown or inverted factor, a key twice.
#[test]
fn tampered_designs_are_refused() {
    let d = design(Method::Sobol, 2);
    d.validate().unwrap();
    for (samples, ok) in [
        (1, false),
        (1_000_000_000, false),
        (usize::MAX, false),
        (4, true),
    ] {
        let t = Design {
            samples,
            ..d.clone()
        };
        assert_eq!(t.validate().is_ok(), ok, "{samples}");
    }
    let mut t = d.clone();
    t.factors[0].key = "cells.k_gg".into();
    assert!(t.validate().unwrap_err().0.contains("cells.k_gg"));
    let mut t = d.clone();
    (t.factors[0].lo, t.factors[0].hi) = (t.factors[0].hi, t.factors[0].lo);
    assert!(t.validate().is_err());
    let mut t = d.clone();
    t.factors[1] = t.factors[0].clone();
    assert!(t.validate().unwrap_err().0.contains("twice"));
    let t = Design {
        second_order: true,
        method: Method::Morris,
        ..d.clone()
    };
    assert!(t.validate().is_err());
    let t = Design {
        factors: Vec::new(),
        ..d
    };
    assert!(t.validate().is_err());
}

#[test]
fn indices_of_a_study_rank_its_parameters() {
    // Outcomes made up from the points: phi_n depends on k_g only.
    let d = design(Method::Sobol, 256);
    let mut s = Samples::default();
    for (r, p) in d.points().iter().enumerate() {
        let mut o = Outcomes::from_values([1.0; OUTCOMES.len()], 0.0);
        o.phi_n = (3.0 * p[0]).sin();
        o.t_days = 30.0;
        s.rows.insert(r, o);
    }
    let all = indices(&d, &s);
    let (strong, weak) = all[0].ranking(&d);
    assert_eq!(strong.len(), 1, "{strong:?} {weak:?}");
    assert_eq!(strong[0].name, "cells.k_g");
    assert_eq!(all[1].variance, 0.0);
    assert_eq!(sample_variance(&[1.0 / 24.0; 5]), 0.0);
    assert!((sample_variance(&[1.0, 2.0, 3.0]) - 1.0).abs() < 1e-15);
    let md = markdown(&d, &s, &all, "poromix sensitivity …", None);
    assert!(md.contains("Matters: cells.k_g"));
    assert!(md.contains("Constant over the runs"));
    let svg = chart_svg(&d, &all[0]);
    assert!(svg.contains("<rect") && svg.ends_with("</svg>\n"));
    let csv = indices_csv(&d, &all);
    assert_eq!(csv.lines().count(), 1 + OUTCOMES.len() * 2);
    assert_eq!(all[0].too_wide(), None);
    // A heavy-tailed outcome on few samples: said to be unconverged.
    let d = design(Method::Sobol, 16);
    let mut s = Samples::default();
    for (r, p) in d.points().iter().enumerate() {
        let mut o = Outcomes::from_values([1.0; OUTCOMES.len()], 0.0);
        o.phi_n = (25.0 * p[0] * p[1]).exp();
        s.rows.insert(r, o);
    }
    let all = indices(&d, &s);
    assert!(all[0].too_wide().is_some(), "{:?}", all[0]);
    assert!(markdown(&d, &s, &all, "c", None).contains("**Not converged:**"));
    assert!(indices2_csv(&d, &all).lines().count() == 1 && chart2_svg(&d, &all[0]).is_none());
}

#[test]
fn a_second_order_study_names_its_interacting_pairs() {
    // phi_n = k_g-coordinate × beta-coordinate (S_12 = 1/7 of the variance, S_1 = S_2 =
    // 3/7); phi_v = the k_g coordinate alone (no interaction).
    // (The second-order estimator is the noisiest: at N = 512 its interval is 0.28 wide.)
    let mut d = design(Method::Sobol, 4096);
    d.second_order = true;
    assert_eq!(d.block(), 6);
    assert_eq!(d.rows(), 4096 * 6);
    let mut s = Samples::default();
    for (r, p) in d.points().iter().enumerate() {
        let mut o = Outcomes::from_values([1.0; OUTCOMES.len()], 0.0);
        o.phi_n = p[0] * p[1];
        o.phi_v = p[0];
        s.rows.insert(r, o);
    }
    let all = indices(&d, &s);
    assert_eq!(all[0].second.len(), 1);
    let p = all[0].second[0];
    assert!((p.value - 1.0 / 7.0).abs() < 0.05, "{p:?}");
    let (pairs, _) = all[0].interactions(&d);
    assert_eq!(pairs.len(), 1, "{pairs:?} {:?}", all[0].second);
    assert_eq!(pairs[0].name, "cells.k_g × cells.beta", "{pairs:?}");
    assert!(all[1].interactions(&d).0.is_empty());
    assert_eq!(all[0].too_wide_second(), None);
    let csv = indices2_csv(&d, &all);
    assert!(csv.starts_with("outcome,key_i,key_j,second,"));
    assert_eq!(csv.lines().count(), 1 + OUTCOMES.len());
    let svg = chart2_svg(&d, &all[0]).expect("a chart");
    assert!(svg.contains("k_g × beta") && svg.ends_with("</svg>\n"));
    let md = markdown(&d, &s, &all, "c", None);
    assert!(md.contains("Interacts: cells.k_g × cells.beta"), "{md}");
    assert!(md.contains("charts/phi_n-pairs.svg"));
    // The design round-trips, and a version-2 file (no second_order) reads as first order.
    let text = serde_json::to_string(&d).unwrap();
    assert_eq!(serde_json::from_str::<Design>(&text).unwrap(), d);
    let old = text.replace(",\"second_order\":true", "");
    assert!(!serde_json::from_str::<Design>(&old).unwrap().second_order);
}

#[test]
fn the_day_of_a_protocol_step_is_a_factor_kept_in_order_and_before_the_end() {
    use crate::model::protocol::ProtocolStep;
    let mut base = Params::default();
    for (day, key) in [(7.0, "culture.traction"), (20.0, "cells.k_g")] {
        base.protocol.push(ProtocolStep {
            day,
            set: [(key.to_string(), toml::Value::Float(1e-6))]
                .into_iter()
                .collect(),
        });
    }
    let f = parse_factor("protocol.1.day=3:12", &base).unwrap();
    assert_eq!((f.key.as_str(), f.lo, f.hi), ("protocol.1.day", 3.0, 12.0));
    let d = Design {
        base: base.clone(),
        factors: vec![f],
        ..design(Method::Morris, 2)
    };
    d.validate().unwrap();
    let p = d.params(&[0.5]).unwrap();
    assert_eq!(p.protocol[0].day, 7.5);
    assert_eq!(d.values(&[1.0]), [12.0]);
    for (raw, says) in [
        (
            "protocol.3.day=3:12",
            "has 2 step(s), numbered from 1, so there is no step 3",
        ),
        // Every K that names no step is told so, whatever it is.
        ("protocol.0.day=3:12", "so there is no step 0"),
        ("protocol.-1.day=3:12", "so there is no step -1"),
        (
            "protocol.18446744073709551616.day=3:12",
            "so there is no step 18446744073709551616",
        ),
        ("protocol.1e23.day=3:12", "so there is no step 1e23"),
        ("protocol.1.day=3:25", "after the day of step 1"),
        ("protocol.2.day=10:31", "time.end_days = 30"),
        ("protocol.1.day=12:3", "LO must be below HI"),
    ] {
        let e = parse_factor(raw, &base).unwrap_err();
        assert!(e.to_string().contains(says), "{raw}: {e}");
    }
    // Without a protocol there is no step to vary.
    let e = parse_factor("protocol.1.day=3:12", &Params::default()).unwrap_err();
    assert!(e.to_string().contains("has 0 step(s)"), "{e}");
}
