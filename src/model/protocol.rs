//! Culture protocols: parameters that change during a run ("static for 7 days, then
//! perfused"). A protocol is a list of steps, each a day and the keys it changes; a preset
//! writes them as
//!
//! ```toml
//! [[protocol]]
//! day = 7
//! set = { "culture.traction" = 1.0, "culture.inflow_velocity" = 5e-3 }
//! ```
//!
//! A step is applied at the first step boundary at or after its day: the time grid of the
//! run is not shifted to meet it (with Δt = 1 h a step at day 7.01 applies at 7 d 1 h).
//! Only the keys [`may_change_during_run`] allows can change: the culture conditions, the
//! O₂ supply and uptake, the cell and matrix rates, the mechanics constants and the time
//! step; not the mesh, the domain, the initial state, the end time, the kinematics, the
//! growth law or the solver. [`Params::validate`] checks a protocol with the rest of the
//! parameters ([`validate`]), so every way in (a preset, `--at`, the explorer's live apply,
//! a sensitivity factor on a step's day) is held to the same rules.

use crate::model::Params;
use crate::model::schema::{self, Key, ParamError, SetErrorKind, Value};
use std::collections::BTreeMap;

pub use crate::model::params::ProtocolStep;
pub use crate::model::schema::may_change_during_run;

/// Adds `set` to `protocol` as a step on `day`: into the step of that very day if there
/// is one (its values replaced where `set` has them), else as a new step in order of day.
pub(crate) fn add_step(
    protocol: &mut Vec<ProtocolStep>,
    day: f64,
    set: impl IntoIterator<Item = (String, toml::Value)>,
) {
    // The steps are in order of day: the place of `day` is found by bisection.
    let at = protocol.partition_point(|s| s.day < day);
    match protocol.get_mut(at).filter(|s| s.day == day) {
        Some(step) => step.set.extend(set),
        None => protocol.insert(
            at,
            ProtocolStep {
                day,
                set: set.into_iter().collect(),
            },
        ),
    }
}

/// The keys whose values differ between `a` and `b` (the protocol aside), with their
/// values in `b`: what an edit of the parameters changed, as a protocol step would set it.
pub fn changed_values(a: &Params, b: &Params) -> BTreeMap<Key, Value> {
    Key::all()
        .filter(|&k| a.get(k) != b.get(k))
        .map(|k| (k, b.get(k)))
        .collect()
}

/// The key of step `k` (1-based) of the protocol, for errors and sensitivity factors:
/// `protocol.K`.
pub(crate) fn step_key(k: usize) -> String {
    format!("protocol.{k}")
}

/// The key of the day of step `k` (1-based): `protocol.K.day`, which `--vary` may vary.
pub(crate) fn day_key(k: usize) -> String {
    format!("protocol.{k}.day")
}

/// The step number K of a `protocol.K.day` key.
pub(crate) fn day_key_step(key: &str) -> Option<usize> {
    let k = key.strip_prefix("protocol.")?.strip_suffix(".day")?;
    k.parse().ok().filter(|&k| k >= 1)
}

/// The key of a value of step `k` (1-based): `protocol.K.set.KEY`.
pub(crate) fn set_key(k: usize, key: &str) -> String {
    format!("protocol.{k}.set.{key}")
}

/// The step boundary each step of `params.protocol` applies at, as a run of `params`
/// without a stop meets them: (time, days; steps done), the first boundary at or after the
/// step's day (to 1e-9 Δt), on the grid of the Δt in force then.
pub fn boundaries(params: &Params) -> Vec<(f64, u64)> {
    match resolve(params) {
        Ok(resolved) => boundaries_of(params, &resolved),
        Err(_) => Vec::new(),
    }
}

/// The number of steps of a run of `end_s` seconds at Δt = `dt_s`: ⌈`end_s`/`dt_s`⌉ (the
/// last one is shortened to land on the end), with a ratio within 1e-9 of a whole number k
/// counted as k (so that 30 days of 1 h is 720 steps whatever the rounding of the
/// product); at least 1.
pub fn step_count(end_s: f64, dt_s: f64) -> u64 {
    let ratio = end_s / dt_s;
    let nearest = ratio.round();
    let steps = if (ratio - nearest).abs() <= 1e-9 * nearest.max(1.0) {
        nearest
    } else {
        ratio.ceil()
    };
    // Valid parameters keep this within 1..=1e7 (`Params::validate`).
    steps.max(1.0) as u64
}

/// The steps a run of `params` takes to `time.end_days` (when nothing stops it): each Δt
/// from the step boundary where a protocol step sets it, as the run counts them; with
/// `resolved`, the parameters after each step. The step after which the last Δt holds is
/// given with the count (`None`: the first Δt holds throughout).
fn steps_in_all(params: &Params, resolved: &[Params]) -> (u64, Option<usize>) {
    let (mut t0, mut n0, mut dt, mut from) = (0.0, 0u64, params.dt_seconds(), None);
    for (k, ((t_days, n), after)) in boundaries_of(params, resolved)
        .into_iter()
        .zip(resolved)
        .enumerate()
    {
        if after.dt_seconds() != dt {
            (t0, n0, dt, from) = (
                t_days * crate::model::params::SECONDS_PER_DAY,
                n,
                after.dt_seconds(),
                Some(k + 1),
            );
        }
    }
    (n0 + step_count(params.end_seconds() - t0, dt), from)
}

/// The steps a run of valid `params` takes to `time.end_days`, its protocol's changes of Δt
/// included (what `check` estimates from).
pub fn steps(params: &Params) -> u64 {
    match resolve(params) {
        Ok(resolved) => steps_in_all(params, &resolved).0,
        Err(_) => step_count(params.end_seconds(), params.dt_seconds()),
    }
}

/// [`boundaries`] with the parameters after each step already resolved.
fn boundaries_of(params: &Params, resolved: &[Params]) -> Vec<(f64, u64)> {
    let day_s = crate::model::params::SECONDS_PER_DAY;
    let (mut t0, mut n0, mut dt) = (0.0, 0u64, params.dt_seconds());
    let mut out = Vec::with_capacity(resolved.len());
    for (step, after) in params.protocol.iter().zip(resolved) {
        let due = step.day * day_s;
        let ratio = ((due - t0) / dt).max(0.0);
        let nearest = ratio.round();
        let k = if (ratio - nearest).abs() * dt <= 1e-9 * dt {
            nearest
        } else {
            ratio.ceil()
        };
        let (t, n) = (t0 + k * dt, n0 + k as u64);
        out.push((t / day_s, n));
        if after.dt_seconds() != dt {
            (t0, n0, dt) = (t, n, after.dt_seconds());
        }
    }
    out
}

fn error(
    step: usize,
    key: String,
    value: impl Into<String>,
    allowed: impl Into<String>,
) -> ParamError {
    ParamError {
        keys: vec![key],
        value: value.into(),
        allowed: allowed.into(),
        why: None,
        step: Some(step),
    }
}

/// An error of step `step` that is not a value out of its range: `why` says what it is.
fn refused(step: usize, key: String, value: impl Into<String>, why: String) -> ParamError {
    ParamError {
        why: Some(why),
        ..error(step, key, value, String::new())
    }
}

/// `params` with the values of step `k` (1-based) set ([`Params::set`]), each of the key's
/// type and in its own range, or the error of the first key that is not.
fn apply_step(params: &mut Params, k: usize, step: &ProtocolStep) -> Result<(), ParamError> {
    for (name, written) in &step.set {
        let typed = Key::parse(name)
            .ok_or_else(|| SetErrorKind::UnknownKey(name.clone()))
            .and_then(|key| {
                let value = Value::from_toml(key, written)?;
                params.set(key, value)
            });
        match typed {
            Ok(()) => {}
            Err(SetErrorKind::OutOfRange { key, value }) => {
                return Err(error(k, set_key(k, name), value, key.doc().range.text()));
            }
            Err(kind) => {
                return Err(refused(
                    k,
                    set_key(k, name),
                    written.to_string(),
                    kind.to_string(),
                ));
            }
        }
    }
    Ok(())
}

/// The parameters after each step of `params.protocol`, in order, each with its protocol
/// emptied: what a run uses from that step's boundary on (when nothing else changes them).
pub fn resolve(params: &Params) -> Result<Vec<Params>, ParamError> {
    let mut current = Params {
        protocol: Vec::new(),
        ..params.clone()
    };
    let mut out = Vec::with_capacity(params.protocol.len());
    for (i, step) in params.protocol.iter().enumerate() {
        let k = i + 1;
        apply_step(&mut current, k, step)?;
        schema::validate_keys(&current).map_err(|e| {
            // A key of this step out of its range is that key's error; a joint constraint
            // the step breaks (e.g. too many steps after a Δt change) is the step's.
            match e.keys.iter().find(|k| step.set.contains_key(*k)) {
                Some(own) if e.keys.len() == 1 => error(k, set_key(k, own), e.value, e.allowed),
                _ => refused(
                    k,
                    step_key(k),
                    format!("day {}", step.day),
                    format!("after this step {e}"),
                ),
            }
        })?;
        out.push(current.clone());
    }
    Ok(out)
}

impl Params {
    /// Rejects impossible values: the first offending key, its value and its allowed range
    /// (each key in its range, then the joint constraints), then the protocol's first bad
    /// step ([`validate`]).
    pub fn validate(&self) -> Result<(), ParamError> {
        schema::validate_keys(self)?;
        validate(self)
    }
}

/// Checks `params.protocol` against `params` (whose own keys are valid): days in
/// 0 <= day < `time.end_days`, strictly increasing; every step changing at least one key,
/// only keys that [`may_change_during_run`], each to a value of its type and range; and the
/// parameters after each step valid together.
pub fn validate(params: &Params) -> Result<(), ParamError> {
    let end = params.time.end_days;
    let mut previous: Option<f64> = None;
    for (i, step) in params.protocol.iter().enumerate() {
        let k = i + 1;
        let day = step.day;
        if !(day.is_finite() && day >= 0.0 && day < end) {
            return Err(error(
                k,
                day_key(k),
                day.to_string(),
                format!("0 <= day < time.end_days = {end}"),
            ));
        }
        if let Some(before) = previous
            && day <= before
        {
            return Err(error(
                k,
                day_key(k),
                day.to_string(),
                format!(
                    "after the day of step {} ({before}): the steps in order, one per day",
                    k - 1
                ),
            ));
        }
        previous = Some(day);
        if step.set.is_empty() {
            return Err(refused(
                k,
                step_key(k),
                "{}",
                "a step sets at least one key, e.g. set = { \"culture.traction\" = 1.0 }".into(),
            ));
        }
        for (key, value) in &step.set {
            if let Some(known) = Key::parse(key)
                && !may_change_during_run(key)
            {
                return Err(refused(
                    k,
                    set_key(k, key),
                    value.to_string(),
                    SetErrorKind::NotDuringRun(known).to_string(),
                ));
            }
        }
    }
    let resolved = resolve(params)?;
    // At most 1e7 steps in all: each Δt counted from where it starts.
    match steps_in_all(params, &resolved) {
        (_, None) => schema::check_step_count(params)?,
        (n, Some(k)) if n as f64 > schema::MAX_STEPS => {
            return Err(refused(
                k,
                step_key(k),
                format!("day {}", params.protocol[k - 1].day),
                format!(
                    "with the Δt of this step on, the run takes {n} steps, more than the 1e7 a run may (raise time.dt_hours)"
                ),
            ));
        }
        _ => {}
    }
    // A step whose first boundary is the end time (or past it) would never apply.
    let end_s = params.end_seconds();
    for (i, (t_days, _)) in boundaries_of(params, &resolved).into_iter().enumerate() {
        let dt = if i == 0 {
            params.dt_seconds()
        } else {
            resolved[i - 1].dt_seconds()
        };
        if t_days * crate::model::params::SECONDS_PER_DAY >= end_s - 1e-9 * dt {
            let day = params.protocol[i].day;
            return Err(refused(
                i + 1,
                day_key(i + 1),
                day.to_string(),
                format!(
                    "the first step boundary at or after day {day} is the end of the run (day {end}): the step would never apply",
                    end = params.time.end_days
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(day: f64, set: &[(&str, toml::Value)]) -> ProtocolStep {
        ProtocolStep {
            day,
            set: set
                .iter()
                .map(|(k, v)| (k.to_string(), v.clone()))
                .collect(),
        }
    }

    fn with(steps: Vec<ProtocolStep>) -> Params {
        Params {
            protocol: steps,
            ..Params::default()
        }
    }

    #[test]
    fn the_keys_that_may_change_are_the_culture_the_rates_mechanics_and_the_time_step() {
        for key in [
            "culture.traction",
            "culture.c_ext",
            "oxygen.c_thr",
            "cells.k_g",
            "mechanics.mu",
            "mechanics.viscosity",
            "time.dt_hours",
        ] {
            assert!(may_change_during_run(key), "{key}");
        }
        for key in [
            "domain.elements",
            "domain.length_cm",
            "initial.a_n",
            "time.end_days",
            "mechanics.kinematics",
            "mechanics.growth_law",
            "solver.tol",
        ] {
            assert!(!may_change_during_run(key), "{key}");
        }
    }

    #[test]
    fn steps_resolve_in_order_on_top_of_each_other() {
        let p = with(vec![
            step(7.0, &[("culture.traction", toml::Value::Float(1.0))]),
            step(9.0, &[("cells.k_g", toml::Value::Float(1e-7))]),
        ]);
        p.validate().unwrap();
        let r = resolve(&p).unwrap();
        assert_eq!(r[0].culture.traction, 1.0);
        assert_eq!(r[0].cells.k_g, Params::default().cells.k_g);
        assert_eq!((r[1].culture.traction, r[1].cells.k_g), (1.0, 1e-7));
        assert!(r.iter().all(|q| q.protocol.is_empty()));
    }

    /// The 1e7 steps a run may take count each Δt from where it starts: a tiny Δt for the
    /// last tenth of a day is allowed, the same Δt from day 1 is not, and the step that sets
    /// it is named.
    #[test]
    fn the_step_limit_counts_what_is_left() {
        let late = with(vec![step(
            29.9,
            &[("time.dt_hours", toml::Value::Float(1e-5))],
        )]);
        late.validate().unwrap();
        // 718 steps of 1 h to day 29.917, then 2 h / 1e-5 h.
        assert_eq!(steps(&late), 718 + 200_000);
        let early = with(vec![step(
            1.0,
            &[("time.dt_hours", toml::Value::Float(1e-5))],
        )]);
        let e = early.validate().unwrap_err();
        assert_eq!(e.key(), "protocol.1", "{e}");
        assert!(e.to_string().contains("more than the 1e7"), "{e}");
        // Without a protocol, the whole run at one Δt, as before.
        let mut whole = Params::default();
        whole.time.dt_hours = 1e-5;
        assert_eq!(whole.validate().unwrap_err().key(), "time.end_days");
    }

    #[test]
    fn bad_steps_name_the_step_and_the_key() {
        let f = toml::Value::Float;
        let cases: Vec<(Vec<ProtocolStep>, &str, &str)> = vec![
            (
                vec![step(40.0, &[("cells.k_g", f(1e-7))])],
                "protocol.1.day",
                "time.end_days",
            ),
            (
                vec![
                    step(7.0, &[("cells.k_g", f(1e-7))]),
                    step(7.0, &[("cells.beta", f(1e-6))]),
                ],
                "protocol.2.day",
                "in order",
            ),
            (
                vec![step(3.0, &[("domain.elements", toml::Value::Integer(200))])],
                "protocol.1.set.domain.elements",
                "may not change",
            ),
            (
                vec![step(3.0, &[("cells.k_g", f(-1.0))])],
                "protocol.1.set.cells.k_g",
                ">= 0",
            ),
            (
                vec![step(3.0, &[("cells.kg", f(1.0))])],
                "protocol.1.set.cells.kg",
                "cells.k_g",
            ),
            (
                vec![step(3.0, &[("time.dt_hours", f(1e-5))])],
                "protocol.1",
                "more than the 1e7 a run may",
            ),
            (vec![step(3.0, &[])], "protocol.1", "at least one key"),
            // Between the last whole step and the end: the step would never apply.
            (
                vec![step(29.99, &[("cells.k_g", f(1e-7))])],
                "protocol.1.day",
                "would never apply",
            ),
        ];
        for (steps, key, says) in cases {
            let e = with(steps).validate().unwrap_err();
            assert_eq!(e.key(), key, "{e}");
            assert!(e.to_string().contains(says), "{key}: {e}");
        }
    }
}
