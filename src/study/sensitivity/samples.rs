//! The study's rows: `samples.csv`, read back (the complete rows of a killed study kept)
//! and merged from slices run elsewhere.

use super::design::{Design, DesignError, MAX_ROW_BYTES};
use crate::study::outcomes::{COMPLETED, OUTCOMES, Outcomes};
use std::collections::BTreeMap;
use std::io::{BufRead, Read};

/// The complete rows of a study, by run number.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Samples {
    /// Outcomes of each run done.
    pub rows: BTreeMap<usize, Outcomes>,
    /// The text of the complete rows (each with its newline), by run number.
    pub lines: BTreeMap<usize, String>,
}

impl Samples {
    /// The complete rows of `src` (a `samples.csv` or a slice of one) for `design`:
    /// `Err` when its header or a row is another study's (the row's `study` is not
    /// [`Design::identity`]), or when it is not a samples file at all (a line longer than
    /// [`MAX_ROW_BYTES`], more lines than the design has runs: it is not read further). A
    /// partial last line (a killed study, even cut inside a character), a row that is not
    /// text, and rows outside the design are left out.
    pub fn read(design: &Design, src: impl Read) -> Result<Self, DesignError> {
        let mut src = std::io::BufReader::new(src);
        let header = design.header();
        let study = design.identity();
        let d = design.factors.len();
        let mut out = Self::default();
        let mut line = Vec::new();
        for n in 0.. {
            line.clear();
            (&mut src)
                .take(MAX_ROW_BYTES as u64 + 1)
                .read_until(b'\n', &mut line)
                .map_err(|e| DesignError(e.to_string()))?;
            if line.len() > MAX_ROW_BYTES {
                return Err(DesignError(format!(
                    "line {} is longer than {MAX_ROW_BYTES} bytes: not a samples file",
                    n + 1
                )));
            }
            // The end, or a partial last line.
            let Some(body) = line.strip_suffix(b"\n") else {
                break;
            };
            if n > design.rows().saturating_mul(2) {
                return Err(DesignError(format!(
                    "more than {n} lines for a study of {} runs: not this study's samples file",
                    design.rows()
                )));
            }
            let Ok(body) = std::str::from_utf8(body) else {
                continue;
            };
            if n == 0 {
                if body.trim_end() != header {
                    return Err(DesignError(format!(
                        "its header `{}` is another study's (expected `{header}`)",
                        body.trim_end()
                    )));
                }
                continue;
            }
            let fields = split_csv(body);
            if fields.len() != 1 + d + OUTCOMES.len() + 3 {
                continue;
            }
            let Ok(run) = fields[0].parse::<usize>() else {
                continue;
            };
            if fields[fields.len() - 1] != study {
                return Err(DesignError(format!(
                    "run {run}'s row is of study {}, and the design is study {study}: the design was edited since the row was written, or the row belongs to another study",
                    fields[fields.len() - 1]
                )));
            }
            if run >= design.rows() {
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
            let t_days = fields[1 + d + OUTCOMES.len()].parse::<f64>();
            if !ok || values[COMPLETED].is_nan() || t_days.is_err() {
                continue;
            }
            out.rows.insert(
                run,
                Outcomes {
                    values,
                    t_days: t_days.unwrap_or(0.0),
                },
            );
            out.lines.insert(run, format!("{body}\n"));
        }
        Ok(out)
    }

    /// The rows as a whole `samples.csv`, sorted by run.
    pub fn to_csv(&self, design: &Design) -> String {
        let mut s = design.header();
        s.push('\n');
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

/// Splits one CSV line (fields quoted with `"` may hold commas and doubled quotes).
fn split_csv(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(ch) = chars.next() {
        match (ch, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut field)),
            _ => field.push(ch),
        }
    }
    out.push(field);
    out
}
