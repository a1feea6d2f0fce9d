//! Every CSV table poromix writes, as typed rows written and read through the `csv` crate:
//! one writer ([`writer`], [`TextRows`], [`line()`]) and one reading path ([`records`], bounded
//! by [`Bound`]) for the whole crate, the headers derived from the row structs
//! ([`columns`]).
//!
//! Tables of a fixed layout are one derived struct a row: `probe.csv` ([`ProbeRow`]),
//! `fields.csv` ([`FieldsRow`]), `indices.csv` ([`SobolRow`] or [`MorrisRow`]) and
//! `indices2.csv` ([`PairRow`]), `steady`'s `states.csv` ([`StateRow`]); [`read_table`]
//! reads them back. Tables whose columns depend
//! on the run are leading fields of their own followed by a derived fixed part: a sweep's
//! `index.csv` (the folder and the varied keys' values, then [`IndexTail`]) and a study's
//! `samples.csv` (the run, the factors' values and the outcomes, then [`SampleTail`]); both
//! are journals ([`super::journal`]); and `steady --continue`'s `branches.csv` (the branch,
//! its regime and the continued key's value, then [`BranchTail`]).
//!
//! Numbers keep the spelling poromix has always written: `{:e}` (`1.5e-3`) in the columns
//! serialized with [`sci`], Rust's `Display` (`0.5`, `1`) in those with [`plain`]; every
//! spelling reads back to the same bits.
//!
//! What each column is, its unit and its type, is declared in [`super::schema`] (the
//! `datapackage.json` of each folder and the outputs page are made from it); the doc
//! comments of the fields below are for the reader of this code.

use csv::ByteRecord;
use serde::de::{self, DeserializeOwned, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::io::{self, Read};

/// The column names of a row struct, in order, as its derived `Deserialize` declares them.
pub fn columns<T: DeserializeOwned>() -> &'static [&'static str] {
    /// A deserializer that only listens for the names of the struct asked for.
    struct Names(&'static [&'static str]);
    impl<'de> de::Deserializer<'de> for &mut Names {
        type Error = de::value::Error;
        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
            Err(de::Error::custom("a row is a struct"))
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _: &'static str,
            fields: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Self::Error> {
            self.0 = fields;
            Err(de::Error::custom("names only"))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes
            byte_buf option unit unit_struct newtype_struct seq tuple tuple_struct map enum
            identifier ignored_any
        }
    }
    let mut names = Names(&[]);
    let _ = T::deserialize(&mut names);
    names.0
}

/// Serializes a number as `{:e}` (`1.5e-3`, `0e0`).
pub fn sci<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(&format_args!("{v:e}"))
}

/// Serializes a number as Rust's `Display` writes it (`0.5`, `30`).
pub fn plain<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(v)
}

/// [`plain`], or an empty field for `None`.
pub(crate) fn plain_or_empty<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(v) => s.collect_str(v),
        None => s.serialize_none(),
    }
}

/// The one CSV writer: `,` between fields, `\n` after each record, a field quoted when it
/// holds a comma, a quote or a line break; no header of its own (each table writes its
/// columns first).
pub fn writer<W: io::Write>(w: W) -> csv::Writer<W> {
    csv::WriterBuilder::new()
        .has_headers(false)
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(w)
}

/// One record as its line of text (with its `\n`): `write` writes its fields through
/// [`writer`].
pub fn line(
    write: impl FnOnce(&mut csv::Writer<&mut Vec<u8>>) -> csv::Result<()>,
) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    let mut w = writer(&mut bytes);
    write(&mut w).map_err(io::Error::other)?;
    w.flush()?;
    drop(w);
    Ok(bytes)
}

/// The line of a header (or any record of text fields), with its `\n`.
pub(crate) fn header_line<T: AsRef<str>>(names: &[T]) -> io::Result<Vec<u8>> {
    line(|w| w.write_record(names.iter().map(|n| n.as_ref())))
}

/// A table's rows as CSV text in memory, written through [`writer`]: what a run's
/// recorder holds before it drains or spills them.
#[derive(Debug)]
pub struct TextRows {
    w: csv::Writer<Vec<u8>>,
}

impl TextRows {
    /// The text of a table of rows `T`, its header written.
    pub fn new<T: DeserializeOwned>() -> Self {
        let mut rows = Self {
            w: writer(Vec::with_capacity(1 << 16)),
        };
        rows.push(columns::<T>());
        rows
    }

    /// Appends one row.
    pub fn push<T: Serialize>(&mut self, row: T) {
        // Writing into memory fails only for a row that is not one record (a bug caught by
        // the tests), never for want of room.
        let _ = self.w.serialize(row);
        let _ = self.w.flush();
    }

    /// The text held.
    pub fn bytes(&self) -> &[u8] {
        self.w.get_ref()
    }

    /// Forgets the text held, keeping the buffer's capacity.
    pub fn clear(&mut self) {
        let old = std::mem::replace(&mut self.w, writer(Vec::new()));
        let mut bytes = old.into_inner().unwrap_or_default();
        bytes.clear();
        self.w = writer(bytes);
    }
}

/// How much of a table is read before it is refused as no file of its kind: no line
/// longer than `row_bytes`, no more than `lines` lines, so a huge file or a device
/// (`/dev/zero`) is not read without end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bound {
    /// The longest line, bytes.
    pub row_bytes: usize,
    /// The most lines (the header counted).
    pub lines: usize,
}

/// Why a table was not read.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// The file could not be read.
    #[error("{0}")]
    Io(#[from] io::Error),
    /// A line longer than [`Bound::row_bytes`].
    #[error("line {line} is longer than {max} bytes")]
    LongLine {
        /// Its number, from 1.
        line: usize,
        /// The bound.
        max: usize,
    },
    /// More lines than [`Bound::lines`].
    #[error("more than {max} lines")]
    TooManyLines {
        /// The bound.
        max: usize,
    },
    /// A header that is not the table's.
    #[error("its header `{found}` is not `{expected}`")]
    Header {
        /// The header found.
        found: String,
        /// The table's header.
        expected: String,
    },
    /// A row of a journal whose identity is another study's ([`super::journal`]).
    #[error("the row of {row} is of {found}, not of {expected}")]
    Foreign {
        /// The row's first field (its folder or run).
        row: String,
        /// The identity it carries.
        found: String,
        /// This study's identity.
        expected: String,
    },
    /// A row that is not one of the table's.
    #[error("line {line}: {why}")]
    Row {
        /// Its number, from 1.
        line: usize,
        /// Why.
        why: String,
    },
}

/// Reads `inner` within a [`Bound`], remembering whether the text ends inside a line (the
/// torn row of a killed writer).
#[derive(Debug)]
struct Bounded<R> {
    inner: R,
    bound: Bound,
    /// Bytes of the current line so far, and complete lines so far.
    line_bytes: usize,
    lines: usize,
    refused: Option<TableError>,
}

impl<R: Read> Read for Bounded<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in &buf[..n] {
            if b == b'\n' {
                self.lines += 1;
                self.line_bytes = 0;
                if self.lines > self.bound.lines {
                    self.refused = Some(TableError::TooManyLines {
                        max: self.bound.lines,
                    });
                }
            } else {
                self.line_bytes += 1;
                if self.line_bytes > self.bound.row_bytes {
                    self.refused = Some(TableError::LongLine {
                        line: self.lines + 1,
                        max: self.bound.row_bytes,
                    });
                }
            }
            if self.refused.is_some() {
                return Err(io::Error::new(io::ErrorKind::InvalidData, "refused"));
            }
        }
        Ok(n)
    }
}

/// The complete records of a table: every line that ends, the header first, and whether a
/// last line without its `\n` (a writer killed mid-row, even inside a character) was left
/// out; the text is refused past `bound` without being read further.
pub fn records(src: impl Read, bound: Bound) -> Result<(Vec<ByteRecord>, bool), TableError> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .terminator(csv::Terminator::Any(b'\n'))
        .from_reader(Bounded {
            inner: src,
            bound,
            line_bytes: 0,
            lines: 0,
            refused: None,
        });
    let mut out = Vec::new();
    let mut rec = ByteRecord::new();
    loop {
        match rdr.read_byte_record(&mut rec) {
            Ok(true) => out.push(rec.clone()),
            Ok(false) => break,
            Err(e) => {
                return Err(match rdr.get_mut().refused.take() {
                    Some(refused) => refused,
                    None => match e.into_kind() {
                        csv::ErrorKind::Io(e) => TableError::Io(e),
                        other => TableError::Io(io::Error::other(format!("{other:?}"))),
                    },
                });
            }
        }
    }
    let torn = rdr.get_ref().line_bytes > 0;
    if torn {
        out.pop();
    }
    Ok((out, torn))
}

/// A record's fields as text (a field that is not UTF-8 lossily).
pub(crate) fn texts(rec: &ByteRecord) -> Vec<String> {
    rec.iter()
        .map(|f| String::from_utf8_lossy(f).into_owned())
        .collect()
}

/// A record's line (with its `\n`), through [`writer`].
pub(crate) fn record_line(rec: &ByteRecord) -> io::Result<Vec<u8>> {
    line(|w| w.write_byte_record(rec))
}

/// The fixed part of a record, its fields after the first `lead`, as a `T`.
pub fn tail<T: DeserializeOwned>(rec: &ByteRecord, lead: usize) -> Result<T, csv::Error> {
    let rest: ByteRecord = rec.iter().skip(lead).collect();
    rest.deserialize(None)
}

/// The rows of a table of a fixed layout `T`, its header checked; a torn last row is left
/// out.
pub fn read_table<T: DeserializeOwned>(src: impl Read, bound: Bound) -> Result<Vec<T>, TableError> {
    let (recs, _) = records(src, bound)?;
    let expected = columns::<T>().join(",");
    let found = recs.first().map(|h| texts(h).join(",")).unwrap_or_default();
    if found != expected {
        return Err(TableError::Header { found, expected });
    }
    recs[1..]
        .iter()
        .enumerate()
        .map(|(k, r)| {
            tail(r, 0).map_err(|why| TableError::Row {
                line: k + 2,
                why: why.to_string(),
            })
        })
        .collect()
}

/// A row of `probe.csv`: one per step at the probe (the node nearest x = L/2; at finite
/// strain the material point X = L/2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProbeRow {
    /// Time, days.
    #[serde(serialize_with = "plain")]
    pub t_days: f64,
    /// Proliferating cells φ_n (volume fraction).
    #[serde(serialize_with = "sci")]
    pub phi_n: f64,
    /// Synthesising cells φ_v (volume fraction).
    #[serde(serialize_with = "sci")]
    pub phi_v: f64,
    /// Quiescent cells φ_q (volume fraction).
    #[serde(serialize_with = "sci")]
    pub phi_q: f64,
    /// Extracellular matrix φ_ECM (volume fraction).
    #[serde(serialize_with = "sci")]
    pub phi_ecm: f64,
    /// Fluid φ_fl = 1 − φ_s (volume fraction).
    #[serde(serialize_with = "sci")]
    pub phi_fl: f64,
    /// O₂ concentration c, g/cm³.
    #[serde(serialize_with = "sci")]
    pub c: f64,
    /// Pressure, dyne/cm².
    #[serde(serialize_with = "sci")]
    pub p: f64,
    /// Displacement, cm.
    #[serde(serialize_with = "sci")]
    pub u: f64,
    /// Nodal isotropy indicator r (MODEL.md §6.5).
    #[serde(serialize_with = "sci")]
    pub r: f64,
    /// The isotropy switch ξ (1 isotropic, 0 anisotropic).
    pub xi: u8,
}

/// A row of `fields.csv`: one node at one field time. `x_cm` is the node's current
/// position, `X_cm` its material coordinate (MODEL.md §9; for small strain x − u), after
/// the columns of small strain so that they keep their places; then `aniso_share`, the
/// node's anisotropic time share over the interval since the previous field row (MODEL.md
/// §6.5; at t = 0, 1 − ξ).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FieldsRow {
    /// Time, days.
    #[serde(serialize_with = "plain")]
    pub t_days: f64,
    /// Current position, cm.
    #[serde(serialize_with = "sci")]
    pub x_cm: f64,
    /// Displacement, cm.
    #[serde(serialize_with = "sci")]
    pub u: f64,
    /// Pressure, dyne/cm².
    #[serde(serialize_with = "sci")]
    pub p: f64,
    /// O₂ concentration c, g/cm³.
    #[serde(serialize_with = "sci")]
    pub c: f64,
    /// Proliferating cells φ_n (volume fraction).
    #[serde(serialize_with = "sci")]
    pub phi_n: f64,
    /// Synthesising cells φ_v (volume fraction).
    #[serde(serialize_with = "sci")]
    pub phi_v: f64,
    /// Quiescent cells φ_q (volume fraction).
    #[serde(serialize_with = "sci")]
    pub phi_q: f64,
    /// Extracellular matrix φ_ECM (volume fraction).
    #[serde(serialize_with = "sci")]
    pub phi_ecm: f64,
    /// Fluid φ_fl = 1 − φ_s (volume fraction).
    #[serde(serialize_with = "sci")]
    pub phi_fl: f64,
    /// Nodal isotropy indicator r (MODEL.md §6.5).
    #[serde(serialize_with = "sci")]
    pub r: f64,
    /// The isotropy switch ξ (1 isotropic, 0 anisotropic).
    pub xi: u8,
    /// Material coordinate, cm.
    #[serde(rename = "X_cm", serialize_with = "sci")]
    pub x_material_cm: f64,
    /// Anisotropic time share since the previous field row.
    #[serde(serialize_with = "plain")]
    pub aniso_share: f64,
}

/// The fixed part of a sweep's `index.csv` row, after the folder and the varied keys'
/// values: the run's headline results and the sweep's identity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IndexTail {
    /// Reached time.end_days.
    pub completed: bool,
    /// Time reached, days.
    #[serde(serialize_with = "plain")]
    pub t_days: f64,
    /// Final probe proliferating cells φ_n.
    #[serde(serialize_with = "sci")]
    pub phi_n: f64,
    /// Final probe synthesising cells φ_v.
    #[serde(serialize_with = "sci")]
    pub phi_v: f64,
    /// Final probe quiescent cells φ_q.
    #[serde(serialize_with = "sci")]
    pub phi_q: f64,
    /// Final probe extracellular matrix φ_ECM.
    #[serde(serialize_with = "sci")]
    pub phi_ecm: f64,
    /// First time the probe is anisotropic, days (empty: never).
    #[serde(serialize_with = "plain_or_empty")]
    pub anisotropy_onset_probe_days: Option<f64>,
    /// Largest |p|, dyne/cm².
    #[serde(serialize_with = "sci")]
    pub peak_pressure: f64,
    /// The solver's stop, in words (empty when completed).
    pub stop: String,
    /// The sweep's identity.
    pub sweep: String,
}

/// The columns of a sweep's `index.csv`: `folder`, the varied keys, [`IndexTail`]'s.
pub fn index_columns<T: AsRef<str>>(keys: &[T]) -> Vec<String> {
    std::iter::once("folder")
        .chain(keys.iter().map(AsRef::as_ref))
        .chain(columns::<IndexTail>().iter().copied())
        .map(str::to_string)
        .collect()
}

/// An `index.csv` row's line: the folder, the varied values, then `tail`.
pub(crate) fn index_line(folder: &str, values: &[String], tail: &IndexTail) -> io::Result<Vec<u8>> {
    line(|w| {
        w.write_field(folder)?;
        for v in values {
            w.write_field(v)?;
        }
        w.serialize(tail)
    })
}

/// The fixed part of a study's `samples.csv` row, after the run, the factors' values and
/// the outcomes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleTail {
    /// Simulated time reached, days.
    #[serde(serialize_with = "sci")]
    pub t_days: f64,
    /// The solver's stop on one line (empty when completed).
    pub stop: String,
    /// The study's identity.
    pub study: String,
}

/// The columns of a study's `samples.csv`: `run`, the factors' keys, the outcomes' names,
/// [`SampleTail`]'s.
pub fn sample_columns<K: AsRef<str>>(keys: &[K], outcomes: &[&str]) -> Vec<String> {
    std::iter::once("run")
        .chain(keys.iter().map(AsRef::as_ref))
        .chain(outcomes.iter().copied())
        .chain(columns::<SampleTail>().iter().copied())
        .map(str::to_string)
        .collect()
}

/// A `samples.csv` row's line: the run, the factors' values and the outcomes (`{:e}`; an
/// outcome that is not finite is an empty field), then `tail`.
pub(crate) fn sample_line(
    run: usize,
    values: &[f64],
    outcomes: &[f64],
    tail: &SampleTail,
) -> io::Result<Vec<u8>> {
    line(|w| {
        w.write_field(run.to_string())?;
        for v in values {
            w.write_field(format!("{v:e}"))?;
        }
        for v in outcomes {
            w.write_field(if v.is_finite() {
                format!("{v:e}")
            } else {
                String::new()
            })?;
        }
        w.serialize(tail)
    })
}

/// A row of a Sobol study's `indices.csv`: one outcome and one factor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SobolRow {
    /// The outcome.
    pub outcome: String,
    /// The factor's key.
    pub key: String,
    /// First-order index S_i.
    #[serde(serialize_with = "sci")]
    pub first: f64,
    /// Its interval's lower end.
    #[serde(serialize_with = "sci")]
    pub first_lo: f64,
    /// Its interval's upper end.
    #[serde(serialize_with = "sci")]
    pub first_hi: f64,
    /// Total index S_T.
    #[serde(serialize_with = "sci")]
    pub total: f64,
    /// Its interval's lower end.
    #[serde(serialize_with = "sci")]
    pub total_lo: f64,
    /// Its interval's upper end.
    #[serde(serialize_with = "sci")]
    pub total_hi: f64,
    /// Blocks the estimate used.
    pub blocks_used: usize,
    /// The outcome's variance over the runs.
    #[serde(serialize_with = "sci")]
    pub variance: f64,
    /// Bootstrap standard deviation of S_i.
    #[serde(serialize_with = "sci")]
    pub first_sd: f64,
    /// Bootstrap standard deviation of S_T.
    #[serde(serialize_with = "sci")]
    pub total_sd: f64,
}

/// A row of a Morris study's `indices.csv`: one outcome and one factor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MorrisRow {
    /// The outcome.
    pub outcome: String,
    /// The factor's key.
    pub key: String,
    /// μ*, the mean absolute elementary effect.
    #[serde(serialize_with = "sci")]
    pub mu_star: f64,
    /// Its interval's lower end.
    #[serde(serialize_with = "sci")]
    pub mu_star_lo: f64,
    /// Its interval's upper end.
    #[serde(serialize_with = "sci")]
    pub mu_star_hi: f64,
    /// μ, the mean elementary effect.
    #[serde(serialize_with = "sci")]
    pub mu: f64,
    /// σ, the elementary effects' standard deviation.
    #[serde(serialize_with = "sci")]
    pub sigma: f64,
    /// Elementary effects used.
    pub effects: usize,
    /// The outcome's variance over the runs.
    #[serde(serialize_with = "sci")]
    pub variance: f64,
}

/// A row of `indices2.csv`: one outcome and one pair of factors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairRow {
    /// The outcome.
    pub outcome: String,
    /// The first factor's key.
    pub key_i: String,
    /// The second factor's key.
    pub key_j: String,
    /// Second-order index S_ij.
    #[serde(serialize_with = "sci")]
    pub second: f64,
    /// Its interval's lower end.
    #[serde(serialize_with = "sci")]
    pub second_lo: f64,
    /// Its interval's upper end.
    #[serde(serialize_with = "sci")]
    pub second_hi: f64,
    /// Blocks the estimate used.
    pub blocks_used: usize,
}

/// A number as `steady`'s tables always spelled it: `0` for zero, else Rust's shortest
/// round-trip `{:e}` (`1e-1`).
fn sci_or_zero_text(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:e}")
    }
}

/// Serializes a number as `steady` always spelled it: `0` for zero, else `{:e}` (`1e-1`).
pub(crate) fn sci_or_zero<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&sci_or_zero_text(*v))
}

/// Serializes a flag as `yes` or `no`.
pub(crate) fn yes_no<S: Serializer>(v: &bool, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(if *v { "yes" } else { "no" })
}

/// Reads a flag written by [`yes_no`].
pub(crate) fn read_yes_no<'de, D: de::Deserializer<'de>>(d: D) -> Result<bool, D::Error> {
    match String::deserialize(d)?.as_str() {
        "yes" => Ok(true),
        "no" => Ok(false),
        other => Err(de::Error::custom(format!(
            "`{other}` is neither yes nor no"
        ))),
    }
}

/// A row of `steady`'s `states.csv`: one steady state of one switch regime.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateRow {
    /// The switch regime, `Hr0Hc1` style (H_r and H_c held).
    pub regime: String,
    /// Proliferating cells φ_n.
    #[serde(serialize_with = "sci_or_zero")]
    pub phi_n: f64,
    /// Synthesising cells φ_v.
    #[serde(serialize_with = "sci_or_zero")]
    pub phi_v: f64,
    /// Quiescent cells φ_q.
    #[serde(serialize_with = "sci_or_zero")]
    pub phi_q: f64,
    /// Extracellular matrix φ_ECM.
    #[serde(serialize_with = "sci_or_zero")]
    pub phi_ecm: f64,
    /// Fluid φ_fl = 1 − Σφ.
    #[serde(serialize_with = "sci_or_zero")]
    pub phi_fl: f64,
    /// The state's isotropy indicator r.
    #[serde(serialize_with = "sci_or_zero")]
    pub r: f64,
    /// The threshold r̄ = `mechanics.isotropy_threshold`/μ.
    #[serde(serialize_with = "sci_or_zero")]
    pub r_bar: f64,
    /// The Jacobian's first eigenvalue, real part, 1/s.
    #[serde(serialize_with = "sci_or_zero")]
    pub lambda1_re: f64,
    /// Its imaginary part, 1/s.
    #[serde(serialize_with = "sci_or_zero")]
    pub lambda1_im: f64,
    /// The second eigenvalue, real part, 1/s.
    #[serde(serialize_with = "sci_or_zero")]
    pub lambda2_re: f64,
    /// Its imaginary part, 1/s.
    #[serde(serialize_with = "sci_or_zero")]
    pub lambda2_im: f64,
    /// The third eigenvalue, real part, 1/s.
    #[serde(serialize_with = "sci_or_zero")]
    pub lambda3_re: f64,
    /// Its imaginary part, 1/s.
    #[serde(serialize_with = "sci_or_zero")]
    pub lambda3_im: f64,
    /// The fourth eigenvalue, real part, 1/s.
    #[serde(serialize_with = "sci_or_zero")]
    pub lambda4_re: f64,
    /// Its imaginary part, 1/s.
    #[serde(serialize_with = "sci_or_zero")]
    pub lambda4_im: f64,
    /// `stable`, `unstable` or `marginal`.
    pub stable: String,
    /// The regime the state's own r and c_ext imply is the one it was solved in.
    #[serde(serialize_with = "yes_no", deserialize_with = "read_yes_no")]
    pub self_consistent: bool,
}

/// The fixed part of a `branches.csv` row of `steady --continue`, after the branch, its
/// regime and the continued key's value (a column named by the key).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BranchTail {
    /// Proliferating cells φ_n.
    #[serde(serialize_with = "sci_or_zero")]
    pub phi_n: f64,
    /// Synthesising cells φ_v.
    #[serde(serialize_with = "sci_or_zero")]
    pub phi_v: f64,
    /// Quiescent cells φ_q.
    #[serde(serialize_with = "sci_or_zero")]
    pub phi_q: f64,
    /// Extracellular matrix φ_ECM.
    #[serde(serialize_with = "sci_or_zero")]
    pub phi_ecm: f64,
    /// The largest real part of the Jacobian's eigenvalues, 1/s.
    #[serde(serialize_with = "sci_or_zero")]
    pub max_re_lambda: f64,
    /// The imaginary part of that eigenvalue, 1/s.
    #[serde(serialize_with = "sci_or_zero")]
    pub max_re_lambda_im: f64,
    /// `stable`, `unstable` or `marginal`.
    pub stable: String,
    /// The regime the state's own r and c_ext imply is the one it was solved in.
    #[serde(serialize_with = "yes_no", deserialize_with = "read_yes_no")]
    pub self_consistent: bool,
    /// The event located at this point (`fold`, `hopf`, `branch`, `switch(H_r)`,
    /// `switch(H_c)`, `boundary(trivial)`), empty for a plain point.
    pub event: String,
}

/// The columns of `branches.csv`: `branch`, `regime`, the continued key, [`BranchTail`]'s.
pub fn branch_columns(key: &str) -> Vec<String> {
    ["branch", "regime", key]
        .into_iter()
        .chain(columns::<BranchTail>().iter().copied())
        .map(str::to_string)
        .collect()
}

/// A `branches.csv` row's line: the branch, its regime and the key's value, then `tail`.
pub(crate) fn branch_line(
    branch: usize,
    regime: &str,
    value: f64,
    tail: &BranchTail,
) -> io::Result<Vec<u8>> {
    line(|w| {
        w.write_field(branch.to_string())?;
        w.write_field(regime)?;
        w.write_field(sci_or_zero_text(value))?;
        w.serialize(tail)
    })
}

/// A whole table of a fixed layout as text: the header of `T`, then `rows`.
pub fn table<T: Serialize + DeserializeOwned>(rows: &[T]) -> String {
    let mut text = TextRows::new::<T>();
    for r in rows {
        text.push(r);
    }
    String::from_utf8_lossy(text.bytes()).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_numbers_keep_their_spelling() {
        assert_eq!(sci_or_zero_text(0.0), "0");
        assert_eq!(sci_or_zero_text(0.1), "1e-1");
        let tail = BranchTail {
            phi_n: 0.0,
            phi_v: 1.5e-3,
            phi_q: 0.0,
            phi_ecm: 0.0,
            max_re_lambda: -2e-7,
            max_re_lambda_im: 0.0,
            stable: "stable".into(),
            self_consistent: true,
            event: "switch(H_r)".into(),
        };
        assert_eq!(
            String::from_utf8(branch_line(3, "Hr1Hc1", 1e-6, &tail).unwrap()).unwrap(),
            "3,Hr1Hc1,1e-6,0,1.5e-3,0,0,-2e-7,0,stable,yes,switch(H_r)\n"
        );
        assert_eq!(
            branch_columns("cells.k_g").join(","),
            "branch,regime,cells.k_g,phi_n,phi_v,phi_q,phi_ecm,max_re_lambda,max_re_lambda_im,stable,self_consistent,event"
        );
    }

    /// The headers are those poromix has always written, column for column.
    #[test]
    fn headers_are_the_files_of_before() {
        let h = |c: &[&str]| c.join(",");
        assert_eq!(
            h(columns::<ProbeRow>()),
            "t_days,phi_n,phi_v,phi_q,phi_ecm,phi_fl,c,p,u,r,xi"
        );
        assert_eq!(
            h(columns::<FieldsRow>()),
            "t_days,x_cm,u,p,c,phi_n,phi_v,phi_q,phi_ecm,phi_fl,r,xi,X_cm,aniso_share"
        );
        assert_eq!(
            index_columns(&["cells.k_g"]).join(","),
            "folder,cells.k_g,completed,t_days,phi_n,phi_v,phi_q,phi_ecm,anisotropy_onset_probe_days,peak_pressure,stop,sweep"
        );
        assert_eq!(
            sample_columns(&["a"], &["o1", "o2"]).join(","),
            "run,a,o1,o2,t_days,stop,study"
        );
        assert_eq!(
            h(columns::<SobolRow>()),
            "outcome,key,first,first_lo,first_hi,total,total_lo,total_hi,blocks_used,variance,first_sd,total_sd"
        );
        assert_eq!(
            h(columns::<MorrisRow>()),
            "outcome,key,mu_star,mu_star_lo,mu_star_hi,mu,sigma,effects,variance"
        );
        assert_eq!(
            h(columns::<PairRow>()),
            "outcome,key_i,key_j,second,second_lo,second_hi,blocks_used"
        );
    }

    /// Rows are spelled as before (`{:e}` and `Display`), quoted only where they must be,
    /// and read back to the same bits; a torn last row is left out.
    #[test]
    fn rows_round_trip_with_their_spelling() {
        let p = ProbeRow {
            t_days: 1.0,
            phi_n: 0.1,
            phi_v: 0.0,
            phi_q: 1.5e-300,
            phi_ecm: f64::NAN,
            phi_fl: 0.9,
            c: 0.2,
            p: -3.0,
            u: 1e-7,
            r: 0.0,
            xi: 1,
        };
        let text = table(&[p, ProbeRow { t_days: 0.125, ..p }]);
        assert_eq!(
            text,
            "t_days,phi_n,phi_v,phi_q,phi_ecm,phi_fl,c,p,u,r,xi\n\
             1,1e-1,0e0,1.5e-300,NaN,9e-1,2e-1,-3e0,1e-7,0e0,1\n\
             0.125,1e-1,0e0,1.5e-300,NaN,9e-1,2e-1,-3e0,1e-7,0e0,1\n"
        );
        let bound = Bound {
            row_bytes: 1000,
            lines: 10,
        };
        let back: Vec<ProbeRow> = read_table(text.as_bytes(), bound).unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!(back[1].t_days, 0.125);
        assert!(back[0].phi_ecm.is_nan() && back[0].phi_q == 1.5e-300);
        let torn: Vec<ProbeRow> = read_table(&text.as_bytes()[..text.len() - 3], bound).unwrap();
        assert_eq!(torn.len(), 1);
        let fixed = IndexTail {
            completed: false,
            t_days: 0.5,
            phi_n: 0.25,
            phi_v: 0.0,
            phi_q: 0.0,
            phi_ecm: 0.0,
            anisotropy_onset_probe_days: None,
            peak_pressure: 2.0,
            stop: "stopped, at \"x\"".into(),
            sweep: "0123".into(),
        };
        let l = index_line("001_a", &["1,2".into()], &fixed).unwrap();
        assert_eq!(
            String::from_utf8(l.clone()).unwrap(),
            "001_a,\"1,2\",false,0.5,2.5e-1,0e0,0e0,0e0,,2e0,\"stopped, at \"\"x\"\"\",0123\n"
        );
        let (recs, _) = records(&l[..], bound).unwrap();
        assert_eq!(recs[0].len(), 12);
        assert_eq!(tail::<IndexTail>(&recs[0], 2).unwrap(), fixed);
        assert_eq!(record_line(&recs[0]).unwrap(), l);
    }

    /// A line beyond the bound, or too many lines, is refused without reading further.
    #[test]
    fn reading_is_bounded() {
        let bound = Bound {
            row_bytes: 100,
            lines: 3,
        };
        let e = records(io::repeat(0).take(1 << 40), bound).unwrap_err();
        assert!(
            matches!(e, TableError::LongLine { line: 1, max: 100 }),
            "{e}"
        );
        let e = records(io::repeat(b'\n').take(1 << 40), bound).unwrap_err();
        assert!(matches!(e, TableError::TooManyLines { max: 3 }), "{e}");
        assert_eq!(records("a\nb\n".as_bytes(), bound).unwrap().0.len(), 2);
    }
}
