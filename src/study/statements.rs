//! The series a checked statement ([`crate::model::statement`]) is judged on, recorded from
//! one run: every quantity at the probe after every step (the probe's rows), and every
//! quantity at every node every [`FIELD_EVERY_HOURS`] (the field rows, on the nodes'
//! reference positions X), plus the last state. A run that stops keeps what it recorded
//! and says where and why ([`Recorded::stop`]).

use crate::model::laws::{self, GrowthLaw};
use crate::model::statement::{Place, QUANTITIES, Quantity};
use crate::model::{Params, statement::Statement, statement::Verdict};
use crate::sim::{SetupError, Simulation, Snapshot};
use crate::study::series::Stop;
use nalgebra::Vector4;

/// Hours between two field rows (the probe's rows are every step).
pub const FIELD_EVERY_HOURS: f64 = 6.0;

/// Quantities recorded, in [`QUANTITIES`] order.
const Q: usize = QUANTITIES.len();

/// Every quantity at every node at one time.
#[derive(Debug, Clone, PartialEq)]
struct FieldRow {
    t_days: f64,
    /// Reference positions X of the nodes, cm.
    x: Vec<f64>,
    /// Per quantity, the nodal values.
    values: Vec<Vec<f64>>,
}

/// What one run recorded for statements.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recorded {
    /// Per step (t = 0 first): the day and every quantity at the probe.
    probe: Vec<(f64, [f64; Q])>,
    /// The field rows.
    fields: Vec<FieldRow>,
    /// The day the run reached.
    pub reached_days: f64,
    /// Where and why the run stopped before the day it was run to, if it did.
    pub stop: Option<Stop>,
    /// The probe's anisotropic days at its last row.
    probe_aniso: Option<f64>,
    /// Every node's anisotropic days at the last field row.
    field_aniso: Vec<f64>,
}

/// The value of `q` at node `i` of `s` under `params` (the parameters in force), with
/// `share` the anisotropic share of the interval that ends at `s`.
fn value(q: Quantity, s: &Snapshot, i: usize, params: &Params, share: f64) -> f64 {
    let phi = Vector4::new(s.phi[0][i], s.phi[1][i], s.phi[2][i], s.phi[3][i]);
    let r_bar = params.isotropy_threshold_strain();
    let growth = || {
        let g = GrowthLaw::from_mechanics(&params.mechanics).strains(&phi);
        laws::non_dividing_growth_strain(&phi, &g)
    };
    match q {
        Quantity::PhiN => phi[0],
        Quantity::PhiV => phi[1],
        Quantity::PhiQ => phi[2],
        Quantity::PhiEcm => phi[3],
        Quantity::PhiFl => s.phi_fl[i],
        Quantity::C => s.c[i],
        Quantity::P => s.p[i],
        Quantity::U => s.u[i],
        Quantity::RRatio => s.r[i] / r_bar,
        Quantity::AnisoShare => share,
        Quantity::Growth => growth() / r_bar,
        Quantity::RPerGrowth => {
            let g = growth();
            if g > 0.0 { s.r[i] / g } else { f64::NAN }
        }
    }
}

/// The anisotropic share at node `i` of the interval from `before` (day, anisotropic days)
/// to `s`; at t = 0 the instantaneous 1 − ξ.
fn share(before: Option<(f64, f64)>, s: &Snapshot, i: usize) -> f64 {
    let fallback = 1.0 - f64::from(s.xi[i]);
    match before {
        Some((t0, a0)) => {
            crate::sim::aniso_share(t0, a0, s.t_days, s.anisotropic_days[i], fallback)
        }
        None => fallback,
    }
}

impl Recorded {
    fn push_probe(&mut self, s: &Snapshot, params: &Params) {
        let i = s.probe.node;
        let before = self.probe.last().map(|(t, _)| *t).zip(self.probe_aniso);
        let sh = share(before, s, i);
        let mut row = [0.0; Q];
        for (k, (_, q)) in QUANTITIES.iter().enumerate() {
            row[k] = value(*q, s, i, params, sh);
        }
        self.probe.push((s.t_days, row));
        self.probe_aniso = Some(s.probe.anisotropic_days);
    }

    fn push_fields(&mut self, s: &Snapshot, params: &Params) {
        let prev = self.fields.last().map(|r| r.t_days);
        let nodes = s.x.len();
        let shares: Vec<f64> = (0..nodes)
            .map(|i| share(prev.zip(self.field_aniso.get(i).copied()), s, i))
            .collect();
        let values = QUANTITIES
            .iter()
            .map(|(_, q)| {
                (0..nodes)
                    .map(|i| value(*q, s, i, params, shares[i]))
                    .collect()
            })
            .collect();
        self.fields.push(FieldRow {
            t_days: s.t_days,
            x: s.x_material.clone(),
            values,
        });
        self.field_aniso.clone_from(&s.anisotropic_days);
    }

    /// (day, value) of `what` at `place` at every output time: the probe's rows for
    /// [`Place::Probe`], the field rows otherwise.
    pub fn points(&self, what: Quantity, place: Place) -> Vec<(f64, f64)> {
        let k = QUANTITIES.iter().position(|(_, q)| *q == what).unwrap_or(0);
        match place {
            Place::Probe => self.probe.iter().map(|(t, v)| (*t, v[k])).collect(),
            _ => self
                .fields
                .iter()
                .map(|r| (r.t_days, place.reduce(&r.x, &r.values[k])))
                .collect(),
        }
    }

    /// The verdict on `statement`: false, with the stop, when the run stopped before the
    /// statement's last day.
    pub fn judge(&self, statement: &Statement) -> Verdict {
        let mut v = statement.judge(&self.points(statement.what, statement.place));
        if let Some(stop) = &self.stop
            && stop.t_days < statement.to_day - 1e-9
        {
            v.holds = false;
            v.detail = format!(
                "the run stopped on day {:.4} at x = {:.4} cm: {}",
                stop.t_days, stop.x_cm, stop.cause
            );
        }
        v
    }
}

/// Runs `params` to the first step at or after `day` (the explorer's scene screen),
/// recording the probe after every step and the fields every [`FIELD_EVERY_HOURS`] and at
/// the last state.
pub(crate) fn record(params: &Params, day: f64) -> Result<Recorded, SetupError> {
    let mut sim = Simulation::new(params.clone())?;
    let mut out = Recorded::default();
    let mut snapshot = sim.snapshot();
    out.push_probe(&snapshot, sim.params());
    out.push_fields(&snapshot, sim.params());
    let every = FIELD_EVERY_HOURS / 24.0;
    let mut next_field = every;
    let result = sim.run_until(day, |sim, _| {
        sim.snapshot_into(&mut snapshot);
        out.push_probe(&snapshot, sim.params());
        if snapshot.t_days >= next_field - 1e-9 {
            out.push_fields(&snapshot, sim.params());
            while next_field <= snapshot.t_days + 1e-9 {
                next_field += every;
            }
        }
    });
    if out.fields.last().map(|r| r.t_days) != Some(sim.time_days()) {
        sim.snapshot_into(&mut snapshot);
        out.push_fields(&snapshot, sim.params());
    }
    out.reached_days = sim.time_days();
    out.stop = result.err().as_ref().map(Stop::from);
    Ok(out)
}
