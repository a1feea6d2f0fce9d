//! The study's rows: `samples.csv`, read back (the complete rows of a killed study kept)
//! and merged from slices run elsewhere.

use super::design::{Design, DesignError};
use crate::artifacts::{journal, rows};
use crate::study::outcomes::{OUTCOMES, Outcomes};
use std::collections::BTreeMap;
use std::io::Read;

/// The complete rows of a study, by run number.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Samples {
    /// Outcomes of each run done.
    pub rows: BTreeMap<usize, Outcomes>,
    /// The text of the complete rows (each with its newline), by run number.
    pub lines: BTreeMap<usize, String>,
    /// The per-day outcomes of each run done ([`Design::day_outcomes`] order; NaN: the run
    /// did not reach the day), by run number; empty without `--outcome-days`.
    pub at_days: BTreeMap<usize, Vec<f64>>,
}

impl Samples {
    /// The complete rows of `src` (a `samples.csv` or a slice of one) for `design`:
    /// `Err` when its header or a row is another study's (the row's `study` is not
    /// [`Design::identity`]), or when it is not a samples file at all (a line longer than
    /// [`MAX_ROW_BYTES`](super::design::MAX_ROW_BYTES), more lines than the design has runs: it is not read further). A
    /// partial last line (a killed study, even cut inside a character), a row that is not
    /// text, and rows outside the design are left out.
    pub fn read(design: &Design, src: impl Read) -> Result<Self, DesignError> {
        let layout = design.journal();
        let (records, _) = journal::read(src, &layout).map_err(|e| Self::refusal(design, e))?;
        Ok(Self::from_records(design, &records))
    }

    /// The rows of `records` (a journal's, [`Design::journal`]) that are rows of `design`:
    /// a run number within the design, its factors' values those the design gives that run
    /// (to the bit: a row whose values were changed on disk is not kept, and the run is
    /// done again), numbers that parse, the completion defined.
    pub(crate) fn from_records(design: &Design, records: &[csv::ByteRecord]) -> Self {
        let d = design.factors.len();
        let mut out = Self::default();
        if records.is_empty() {
            return out;
        }
        let points = design.points();
        for rec in records {
            let fields = rows::texts(rec);
            let Ok(run) = fields[0].parse::<usize>() else {
                continue;
            };
            if run >= design.rows() || std::str::from_utf8(rec.as_slice()).is_err() {
                continue;
            }
            let regenerated = design.values(&points[run]);
            let as_designed = fields[1..1 + d]
                .iter()
                .zip(&regenerated)
                .all(|(f, v)| f.parse::<f64>().is_ok_and(|x| x.to_bits() == v.to_bits()));
            if !as_designed {
                continue;
            }
            let mut values = [f64::NAN; OUTCOMES.len()];
            let mut ok = true;
            for (k, f) in fields[1 + d..1 + d + OUTCOMES.len()].iter().enumerate() {
                if f.is_empty() {
                    continue;
                }
                match f.parse::<f64>() {
                    Ok(v) => values[k] = v,
                    Err(_) => ok = false,
                }
            }
            let n = OUTCOMES.len() + design.day_outcomes().len();
            let mut at_days = vec![f64::NAN; n - OUTCOMES.len()];
            for (k, f) in fields[1 + d + OUTCOMES.len()..1 + d + n].iter().enumerate() {
                if f.is_empty() {
                    continue;
                }
                match f.parse::<f64>() {
                    Ok(v) => at_days[k] = v,
                    Err(_) => ok = false,
                }
            }
            let tail = rows::tail::<rows::SampleTail>(rec, 1 + d + n);
            let (Ok(tail), Ok(line)) = (tail, rows::record_line(rec)) else {
                continue;
            };
            let outcomes = Outcomes::from_values(values, tail.t_days);
            if !ok || outcomes.completed.is_nan() {
                continue;
            }
            out.rows.insert(run, outcomes);
            if !at_days.is_empty() {
                out.at_days.insert(run, at_days);
            }
            out.lines
                .insert(run, String::from_utf8_lossy(&line).into_owned());
        }
        out
    }

    /// A samples file of `design` refused, in words.
    pub fn refusal(design: &Design, e: rows::TableError) -> DesignError {
        use rows::TableError;
        DesignError(match e {
            TableError::LongLine { .. } => format!("{e}: not a samples file"),
            TableError::TooManyLines { max } => format!(
                "more than {max} lines for a study of {} runs: not this study's samples file",
                design.rows()
            ),
            TableError::Header { found, expected } => {
                format!("its header `{found}` is another study's (expected `{expected}`)")
            }
            TableError::Foreign {
                row,
                found,
                expected,
            } => format!(
                "run {row}'s row is of study {found}, and the design is study {expected}: the design was edited since the row was written, or the row belongs to another study"
            ),
            e => e.to_string(),
        })
    }

    /// The rows as a whole `samples.csv`, sorted by run.
    pub fn to_csv(&self, design: &Design) -> String {
        let header = rows::header_line(&design.columns()).unwrap_or_default();
        let mut s = String::from_utf8_lossy(&header).into_owned();
        for l in self.lines.values() {
            s.push_str(l);
        }
        s
    }

    /// Adds `other`'s rows (a slice's); a run in both must have the same row.
    pub fn merge(&mut self, other: Self) -> Result<(), DesignError> {
        for (run, line) in other.lines {
            if let Some(mine) = self.lines.get(&run)
                && *mine != line
            {
                return Err(DesignError(format!(
                    "run {run} has two different rows (`{}` and `{}`)",
                    mine.trim_end(),
                    line.trim_end()
                )));
            }
            if let Some(o) = other.rows.get(&run) {
                self.rows.insert(run, *o);
            }
            if let Some(v) = other.at_days.get(&run) {
                self.at_days.insert(run, v.clone());
            }
            self.lines.insert(run, line);
        }
        Ok(())
    }

    /// The runs of `design` not done yet.
    pub fn missing(&self, design: &Design) -> Vec<usize> {
        (0..design.rows())
            .filter(|r| !self.rows.contains_key(r))
            .collect()
    }
}
