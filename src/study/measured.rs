//! A run's folder read back (`probe.csv`, `fields.csv`, `summary.json`), and what it says
//! of a measured quantity ([`crate::model::measurements`]) at a place and a time: the
//! probe's rows (every step) for `where = probe`, the field rows (every field time,
//! reduced over the reference positions X as the lessons' statements are) elsewhere,
//! linear in time between rows. Figures draw these series over data; a fit compares them.

use crate::artifacts::rows::{Bound, FieldsRow, ProbeRow, read_table};
use crate::artifacts::summary::Summary;
use crate::artifacts::{ReadError, read_text_bounded};
use crate::model::Params;
use crate::model::measurements::{Measurement, Sum};
use crate::model::statement::Place;
use crate::sim::{Observer, Snapshot};
use crate::study::output::{FieldGrid, field_rows, probe_row};
use crate::study::runner::{self, RunOptions};
use std::path::{Path, PathBuf};

/// The largest table read: 64 MiB (a 30-day run at N = 100 writes 1.8 MB of fields).
const MAX_TABLE_BYTES: u64 = 64 << 20;

/// The rows a table may have: a long run's probe (one row per step) or fields.
const BOUND: Bound = Bound {
    row_bytes: 4096,
    lines: 20_000_000,
};

/// A run's folder, read.
#[derive(Debug, Clone, PartialEq)]
pub struct RunData {
    /// The folder.
    pub folder: PathBuf,
    /// Its `summary.json`.
    pub summary: Summary,
    /// Its `probe.csv`.
    pub probe: Vec<ProbeRow>,
    /// Its `fields.csv`.
    pub fields: Vec<FieldsRow>,
}

/// The values of [`crate::model::measurements::MEASURABLE`]'s columns in a probe row.
pub fn probe_columns(r: &ProbeRow) -> [f64; 10] {
    [
        r.phi_n,
        r.phi_v,
        r.phi_q,
        r.phi_ecm,
        r.phi_fl,
        r.c,
        r.p,
        r.u,
        r.r,
        f64::from(r.xi),
    ]
}

/// The values of [`crate::model::measurements::MEASURABLE`]'s columns in a field row.
pub fn field_columns(r: &FieldsRow) -> [f64; 10] {
    [
        r.phi_n,
        r.phi_v,
        r.phi_q,
        r.phi_ecm,
        r.phi_fl,
        r.c,
        r.p,
        r.u,
        r.r,
        f64::from(r.xi),
    ]
}

/// Reads the table `name` of `folder`.
fn table<T: serde::de::DeserializeOwned>(folder: &Path, name: &str) -> Result<Vec<T>, ReadError> {
    let path = folder.join(name);
    let text =
        read_text_bounded(&path, MAX_TABLE_BYTES).map_err(|e| ReadError::unreadable(&path, &e))?;
    read_table::<T>(text.as_bytes(), BOUND).map_err(|e| ReadError::NotA {
        path,
        what: "run table",
        reason: e.to_string(),
    })
}

impl RunData {
    /// The run in `folder`: an error naming the file that is missing or not a run's.
    pub fn read(folder: &Path) -> Result<Self, ReadError> {
        Ok(Self {
            folder: folder.to_path_buf(),
            summary: Summary::read(&folder.join("summary.json"))?,
            probe: table(folder, "probe.csv")?,
            fields: table(folder, "fields.csv")?,
        })
    }

    /// The construct's length, cm.
    pub fn length_cm(&self) -> f64 {
        self.summary.parameters.domain.length_cm
    }

    /// The run's last time, days (its probe's last row).
    pub fn last_day(&self) -> f64 {
        self.probe.last().map_or(0.0, |r| r.t_days)
    }

    /// The field rows by time: (t, the rows of that time, in X order).
    pub fn frames(&self) -> Vec<(f64, &[FieldsRow])> {
        let mut out = Vec::new();
        let mut start = 0;
        for i in 1..=self.fields.len() {
            if i == self.fields.len() || self.fields[i].t_days != self.fields[start].t_days {
                out.push((self.fields[start].t_days, &self.fields[start..i]));
                start = i;
            }
        }
        out
    }

    /// `q` at `place` over time: every step at the probe, every field time elsewhere.
    pub fn series(&self, q: &Sum, place: &Place) -> Vec<(f64, f64)> {
        match place {
            Place::Probe => self
                .probe
                .iter()
                .map(|r| (r.t_days, q.of(&probe_columns(r))))
                .collect(),
            _ => self
                .frames()
                .into_iter()
                .map(|(t, rows)| {
                    let x: Vec<f64> = rows.iter().map(|r| r.x_material_cm).collect();
                    let v: Vec<f64> = rows.iter().map(|r| q.of(&field_columns(r))).collect();
                    (t, place.reduce(&x, &v))
                })
                .collect(),
        }
    }

    /// What the run says of measurement `m`: its series linear between the two rows around
    /// `m.day`; `None` for a day outside the run's rows.
    pub fn at(&self, m: &Measurement) -> Option<f64> {
        interpolate(&self.series(&m.quantity, &m.place), m.day)
    }
}

/// The rows of a run kept in memory as it runs: every probe row, and every node on the
/// field grid (none without one), as `probe.csv` and `fields.csv` would hold them.
struct Rows {
    grid: Option<FieldGrid>,
    probe: Vec<ProbeRow>,
    fields: Vec<FieldsRow>,
    last_field: Option<(f64, Vec<f64>)>,
}

impl Observer for Rows {
    fn observe(&mut self, s: &Snapshot) -> std::io::Result<()> {
        self.probe.push(probe_row(s));
        if self.grid.is_some_and(|g| g.contains(s.step)) {
            self.fields.extend(field_rows(s, &mut self.last_field));
        }
        Ok(())
    }
}

/// Runs `params` (named `name`) and keeps its rows in memory, as its folder would hold
/// them: the field rows every `field_every_hours` when `fields`, none otherwise (a fit to
/// probe data needs none, and writing and reading them back was most of a fit's time).
/// An error for a run that cannot start or that stops: a stopped run is no model value.
pub fn run_in_memory(
    name: &str,
    params: Params,
    field_every_hours: f64,
    fields: bool,
) -> Result<RunData, String> {
    let grid = fields.then(|| FieldGrid::new(field_every_hours, params.time.dt_hours));
    let mut rows = Rows {
        grid,
        probe: Vec::new(),
        fields: Vec::new(),
        last_field: None,
    };
    let opts = RunOptions {
        field_every_hours,
        files: None,
        history: false,
    };
    let outcome =
        runner::execute_with(name, params, &opts, &mut [&mut rows]).map_err(|e| e.to_string())?;
    if let Some(e) = &outcome.error {
        return Err(format!("the run stopped: {e}"));
    }
    Ok(RunData {
        folder: PathBuf::new(),
        summary: outcome.summary(name, &[]),
        probe: rows.probe,
        fields: rows.fields,
    })
}

/// `series` (ascending times) at `t`, linear between rows; `None` outside it.
pub fn interpolate(series: &[(f64, f64)], t: f64) -> Option<f64> {
    let first = series.first()?;
    let last = series.last()?;
    if !(first.0..=last.0).contains(&t) {
        return None;
    }
    let i = series.partition_point(|(ti, _)| *ti < t);
    if i == 0 || series[i].0 == t {
        return Some(series[i].1);
    }
    let (a, b) = (series[i - 1], series[i]);
    Some(a.1 + (t - a.0) / (b.0 - a.0) * (b.1 - a.1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_series_is_interpolated_linearly_inside_it_only() {
        let s = [(0.0, 0.0), (1.0, 10.0), (3.0, 30.0)];
        assert_eq!(interpolate(&s, 0.5), Some(5.0));
        assert_eq!(interpolate(&s, 1.0), Some(10.0));
        assert_eq!(interpolate(&s, 2.0), Some(20.0));
        assert_eq!(interpolate(&s, 3.0), Some(30.0));
        assert_eq!(interpolate(&s, 3.5), None);
        assert_eq!(interpolate(&s, -0.1), None);
        assert_eq!(interpolate(&[], 0.0), None);
    }
}
