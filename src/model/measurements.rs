//! Measured data, as a CSV file with one measurement per line:
//!
//! ```text
//! day,where,quantity,value,sigma
//! 5,probe,phi_n+phi_v+phi_q,0.061,0.003
//! 10,0.02,c,1.4e-7,1e-8
//! ```
//!
//! - `day`: the time of the measurement, days (≥ 0);
//! - `where`: a place in the words of the lessons' statements ([`Place`]): `probe`, `wall`,
//!   `fluid`, `max`, `min`, `mean`, or a reference position X in cm (0 ≤ X ≤ L);
//! - `quantity`: a column of `probe.csv` ([`MEASURABLE`]), or a sum of them joined by `+`
//!   (`phi_n+phi_v+phi_q`, the cells);
//! - `value` and `sigma`: the measurement and its standard deviation (> 0), in the
//!   column's unit (CGS, as `probe.csv` has it).
//!
//! Empty lines and lines starting with `#` are skipped. [`parse`] checks every field and
//! names the file, the line and the column of the first that is wrong, with what is allowed.
//! `poromix figure --data` draws such a file over a run; a fit reads the same file.

use crate::model::statement::{PLACE_NAMES, Place};
use std::fmt;

/// The quantities a measurement can name: the columns of `probe.csv` after `t_days`, with
/// their symbol and CGS unit ("1" for a volume fraction or a plain number).
pub const MEASURABLE: [(&str, &str, &str); 10] = [
    ("phi_n", "φ_n", "1"),
    ("phi_v", "φ_v", "1"),
    ("phi_q", "φ_q", "1"),
    ("phi_ecm", "φ_ECM", "1"),
    ("phi_fl", "φ_fl", "1"),
    ("c", "c", "g/cm³"),
    ("p", "p", "dyne/cm²"),
    ("u", "u", "cm"),
    ("r", "r", "1"),
    ("xi", "ξ", "1"),
];

/// The header line a data file starts with.
pub const HEADER: &str = "day,where,quantity,value,sigma";

/// A sum of measurable quantities (one term for a plain column).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Sum {
    /// Indices into [`MEASURABLE`], in the order written.
    pub terms: Vec<usize>,
}

impl Sum {
    /// The sum named `text` (`phi_n+phi_v`), or the term that is not measurable.
    pub fn parse(text: &str) -> Result<Self, String> {
        let terms = text
            .split('+')
            .map(|t| {
                let t = t.trim();
                MEASURABLE
                    .iter()
                    .position(|(n, _, _)| *n == t)
                    .ok_or_else(|| t.to_string())
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self { terms })
    }

    /// Its name as written in a file (`phi_n+phi_v`).
    pub fn name(&self) -> String {
        self.names().join("+")
    }

    /// The column names of its terms.
    pub fn names(&self) -> Vec<&'static str> {
        self.terms.iter().map(|&k| MEASURABLE[k].0).collect()
    }

    /// Its symbols joined by ` + ` (`φ_n + φ_v`).
    pub fn symbol(&self) -> String {
        let s: Vec<&str> = self.terms.iter().map(|&k| MEASURABLE[k].1).collect();
        s.join(" + ")
    }

    /// Its unit: its terms' (a sum of quantities of different units is refused by
    /// [`parse`], so they agree).
    pub fn unit(&self) -> &'static str {
        self.terms.first().map_or("1", |&k| MEASURABLE[k].2)
    }

    /// Its value from the values of [`MEASURABLE`]'s columns, in their order.
    pub fn of(&self, columns: &[f64; 10]) -> f64 {
        self.terms.iter().map(|&k| columns[k]).sum()
    }
}

/// One measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// The line of the file it is on (1 is the header).
    pub line: usize,
    /// Time, days.
    pub day: f64,
    /// Where.
    pub place: Place,
    /// What.
    pub quantity: Sum,
    /// The value, in the quantity's unit.
    pub value: f64,
    /// Its standard deviation (> 0), same unit.
    pub sigma: f64,
}

/// A data file that is not right: where, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DataError {
    /// The file as given.
    pub path: String,
    /// The line, from 1.
    pub line: usize,
    /// The column (character) where the wrong field starts, from 1.
    pub column: usize,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for DataError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.path, self.line, self.column, self.message
        )
    }
}

impl std::error::Error for DataError {}

/// The measurements of the data file `text` (named `path` in errors) for a construct of
/// length `length_cm`: the first wrong field is an error naming its line and column and
/// what is allowed there. A file with no measurement is refused.
pub fn parse(text: &str, path: &str, length_cm: f64) -> Result<Vec<Measurement>, DataError> {
    let err = |line: usize, column: usize, message: String| DataError {
        path: path.to_string(),
        line,
        column,
        message,
    };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let header = lines.by_ref().find(|(_, l)| !skipped(l));
    match header {
        Some((_, l)) if l.trim().trim_start_matches('\u{feff}') == HEADER => {}
        Some((n, l)) => {
            return Err(err(
                n,
                1,
                format!("the header is `{}`, expected `{HEADER}`", l.trim()),
            ));
        }
        None => return Err(err(1, 1, format!("empty: expected the header `{HEADER}`"))),
    }
    let places: Vec<&str> = PLACE_NAMES.iter().map(|(n, _)| *n).collect();
    let quantities: Vec<&str> = MEASURABLE.iter().map(|(n, _, _)| *n).collect();
    let mut out = Vec::new();
    for (n, l) in lines {
        if skipped(l) {
            continue;
        }
        // Fields with the character column each starts at.
        let mut fields = Vec::new();
        let mut start = 0;
        for part in l.split(',') {
            let col = 1 + l[..start].chars().count() + (part.len() - part.trim_start().len());
            fields.push((part.trim(), col));
            start += part.len() + 1;
        }
        if fields.len() != 5 {
            return Err(err(
                n,
                1,
                format!(
                    "{} fields, expected 5: {HEADER} (no commas inside a field)",
                    fields.len()
                ),
            ));
        }
        let number = |(s, c): (&str, usize), what: &str| -> Result<f64, DataError> {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(n, c, format!("{what} `{s}` is not a finite number")))
        };
        let day = number(fields[0], "day")?;
        if day < 0.0 {
            return Err(err(n, fields[0].1, format!("day {day} is before day 0")));
        }
        let (w, wc) = fields[1];
        let place = Place::from_text(w, length_cm).ok_or_else(|| {
            err(
                n,
                wc,
                format!(
                    "where `{w}`: one of {}, or a reference position X in cm, 0 to {length_cm}",
                    places.join(", ")
                ),
            )
        })?;
        let (q, qc) = fields[2];
        let quantity = Sum::parse(q).map_err(|bad| {
            err(
                n,
                qc,
                format!(
                    "quantity `{bad}`: one of {}, or a sum of them such as phi_n+phi_v+phi_q",
                    quantities.join(", ")
                ),
            )
        })?;
        let units: Vec<&str> = quantity.terms.iter().map(|&k| MEASURABLE[k].2).collect();
        if units.iter().any(|u| *u != units[0]) {
            return Err(err(
                n,
                qc,
                format!("quantity `{q}` adds different units ({})", units.join(", ")),
            ));
        }
        let value = number(fields[3], "value")?;
        let sigma = number(fields[4], "sigma")?;
        if sigma <= 0.0 {
            return Err(err(
                n,
                fields[4].1,
                format!("sigma {sigma}: must be > 0 (the measurement's standard deviation)"),
            ));
        }
        out.push(Measurement {
            line: n,
            day,
            place,
            quantity,
            value,
            sigma,
        });
    }
    if out.is_empty() {
        return Err(err(1, 1, "no measurement after the header".into()));
    }
    Ok(out)
}

/// An empty line or a comment.
fn skipped(line: &str) -> bool {
    let t = line.trim();
    t.is_empty() || t.starts_with('#')
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: f64 = 0.1;

    #[test]
    fn a_file_reads_into_measurements() {
        let text = "# cells and O2\nday,where,quantity,value,sigma\n5,probe,phi_n+phi_v+phi_q,0.061,0.003\n\n10, 0.02 ,c,1.4e-7,1e-8\n20,mean,p,-3,0.5\n";
        let m = parse(text, "d.csv", L).unwrap();
        assert_eq!(m.len(), 3);
        assert_eq!(m[0].line, 3);
        assert_eq!(m[0].quantity.name(), "phi_n+phi_v+phi_q");
        assert_eq!(m[0].quantity.symbol(), "φ_n + φ_v + φ_q");
        assert_eq!(m[1].place, Place::At(0.02));
        assert_eq!(m[1].quantity.unit(), "g/cm³");
        assert_eq!(m[2].place, Place::Mean);
        let mut cols = [0.0; 10];
        cols[0] = 1.0;
        cols[2] = 0.5;
        assert_eq!(m[0].quantity.of(&cols), 1.5);
    }

    /// Each wrong field is named by file, line and column, with what is allowed.
    #[test]
    fn a_wrong_field_is_named_by_line_and_column() {
        let h = "day,where,quantity,value,sigma\n";
        let cases = [
            ("5,probe,phi_n,0.1,0.01,3\n", 2, 1, "6 fields"),
            ("x,probe,phi_n,0.1,0.01\n", 2, 1, "day `x`"),
            ("-1,probe,phi_n,0.1,0.01\n", 2, 1, "before day 0"),
            (
                "5,centre,phi_n,0.1,0.01\n",
                2,
                3,
                "one of probe, wall, fluid",
            ),
            ("5,0.5,phi_n,0.1,0.01\n", 2, 3, "0 to 0.1"),
            (
                "5,probe,cells,0.1,0.01\n",
                2,
                9,
                "quantity `cells`: one of phi_n",
            ),
            ("5,probe,phi_n+c,0.1,0.01\n", 2, 9, "adds different units"),
            ("5,probe,phi_n,NaN,0.01\n", 2, 15, "value `NaN`"),
            ("5,probe,phi_n,0.1,0\n", 2, 19, "must be > 0"),
        ];
        for (row, line, column, says) in cases {
            let e = parse(&format!("{h}{row}"), "d.csv", L).unwrap_err();
            assert_eq!((e.line, e.column), (line, column), "{row}: {e}");
            assert!(
                e.to_string()
                    .starts_with(&format!("d.csv:{line}:{column}: "))
            );
            assert!(e.message.contains(says), "{row}: {e}");
        }
        let e = parse("day,where,what\n", "d.csv", L).unwrap_err();
        assert!(
            e.message
                .contains("expected `day,where,quantity,value,sigma`")
        );
        assert!(
            parse(h, "d.csv", L)
                .unwrap_err()
                .message
                .contains("no measurement")
        );
        assert!(parse("", "d.csv", L).unwrap_err().message.contains("empty"));
    }
}
