//! What every column of every CSV table means, declared once in code: its name, unit,
//! description and type ([`Column`], for each row struct of [`super::rows`] through
//! [`Described`]), and the `datapackage.json` written beside the tables of each output
//! folder from those declarations ([`package_json`]): a [Frictionless Data
//! Package](https://specs.frictionlessdata.io/data-package/) whose resources are the
//! folder's CSV files, each with its [Table
//! Schema](https://specs.frictionlessdata.io/table-schema/), so that a reader (pandas, R,
//! `frictionless`) knows the unit of every column. The CSV headers are not changed.
//!
//! Units are CGS written in plain text (`cm`, `dyne/cm^2`, `g/cm^3`, `1/s`), `d` for days
//! and `1` for a volume fraction or any other dimensionless number ([`unit_text`], from
//! [`Unit::cgs`]). The columns whose names depend on the run (a sweep's varied keys, a
//! study's factors and outcomes, the continued key of `steady --continue`) take their unit
//! and meaning from the parameter schema ([`Field::key`]) and from the outcomes'
//! declarations.

use super::rows::{
    BranchTail, FieldsRow, IndexTail, MorrisRow, PairRow, ProbeRow, SampleTail, SobolRow, StateRow,
};
use crate::model::schema::{self, Slot, Unit};
use serde::Serialize;
use std::io;

/// A column's type, as Table Schema names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A real number (`1.5e-3`, `0.5`, `NaN`).
    Number,
    /// A whole number.
    Integer,
    /// `true` or `false`.
    Boolean,
    /// `yes` or `no` (a Table Schema boolean with those words).
    YesNo,
    /// Text.
    String,
}

impl Kind {
    /// The Table Schema type.
    pub const fn table_schema(self) -> &'static str {
        match self {
            Kind::Number => "number",
            Kind::Integer => "integer",
            Kind::Boolean | Kind::YesNo => "boolean",
            Kind::String => "string",
        }
    }
}

/// One column of a table of a fixed layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// Its name in the header.
    pub name: &'static str,
    /// Its unit (`None` for text and flags).
    pub unit: Option<Unit>,
    /// What it is.
    pub description: &'static str,
    /// Its type.
    pub kind: Kind,
}

impl Column {
    /// The unit as [`unit_text`] writes it.
    pub fn unit_text(&self) -> Option<String> {
        self.unit.and_then(|u| unit_text(u.cgs()))
    }
}

/// A row struct whose columns are declared: [`Described::COLUMNS`] are its header's
/// columns, in order (a test holds them to [`super::rows::columns`]).
pub trait Described {
    /// Its columns, in header order.
    const COLUMNS: &'static [Column];
}

/// A CGS unit as the data files write it: `–` (a plain number or a fraction) as `1`,
/// `days` as `d`, superscripts as powers (`g/cm³` as `g/cm^3`); `None` for a named option
/// (`choice`), which has no unit.
pub fn unit_text(cgs: &str) -> Option<String> {
    match cgs {
        "choice" | "" => None,
        "–" => Some("1".into()),
        "days" => Some("d".into()),
        other => Some(
            other
                .replace('²', "^2")
                .replace('³', "^3")
                .replace('⁶', "^6"),
        ),
    }
}

const fn col(name: &'static str, unit: Unit, description: &'static str) -> Column {
    Column {
        name,
        unit: Some(unit),
        description,
        kind: Kind::Number,
    }
}

const fn text(name: &'static str, description: &'static str) -> Column {
    Column {
        name,
        unit: None,
        description,
        kind: Kind::String,
    }
}

const fn count(name: &'static str, description: &'static str) -> Column {
    Column {
        name,
        unit: Some(Unit::Dimensionless),
        description,
        kind: Kind::Integer,
    }
}

const FRACTION: Unit = Unit::VolumeFraction;
const T_DAYS: Column = col("t_days", Unit::Day, "Time.");
const PHI_N: Column = col(
    "phi_n",
    FRACTION,
    "Proliferating cells φ_n, volume fraction.",
);
const PHI_V: Column = col(
    "phi_v",
    FRACTION,
    "Synthesising cells φ_v, volume fraction.",
);
const PHI_Q: Column = col("phi_q", FRACTION, "Quiescent cells φ_q, volume fraction.");
const PHI_ECM: Column = col(
    "phi_ecm",
    FRACTION,
    "Extracellular matrix φ_ECM, volume fraction.",
);
const PHI_FL: Column = col("phi_fl", FRACTION, "Fluid φ_fl = 1 − φ_s, volume fraction.");
const C: Column = col("c", Unit::Oxygen, "O₂ concentration c.");
const P: Column = col("p", Unit::DynePerSquareCentimetre, "Pressure p.");
const U: Column = col("u", Unit::Centimetre, "Displacement u.");
const R: Column = col(
    "r",
    Unit::Dimensionless,
    "Nodal isotropy indicator r = |φ_s ∂u/∂x − g_n φ_n|, a dimensionless strain (MODEL.md §6.1); the node is anisotropic above r̄ (§6.5).",
);
const XI: Column = Column {
    name: "xi",
    unit: Some(Unit::Dimensionless),
    description: "The isotropy switch ξ (1 isotropic, 0 anisotropic).",
    kind: Kind::Integer,
};
const STABLE: Column = text("stable", "`stable`, `unstable` or `marginal`.");
const SELF_CONSISTENT: Column = Column {
    name: "self_consistent",
    unit: None,
    description: "`yes` when the regime the state's own r and c_ext imply is the one it was solved in, else `no`.",
    kind: Kind::YesNo,
};
const LO: &str = "Its interval's lower end.";
const HI: &str = "Its interval's upper end.";
const INDEX: Unit = Unit::Dimensionless;

impl Described for ProbeRow {
    const COLUMNS: &'static [Column] =
        &[T_DAYS, PHI_N, PHI_V, PHI_Q, PHI_ECM, PHI_FL, C, P, U, R, XI];
}

impl Described for FieldsRow {
    const COLUMNS: &'static [Column] = &[
        T_DAYS,
        col("x_cm", Unit::Centimetre, "Current position x of the node."),
        U,
        P,
        C,
        PHI_N,
        PHI_V,
        PHI_Q,
        PHI_ECM,
        PHI_FL,
        R,
        XI,
        col(
            "X_cm",
            Unit::Centimetre,
            "Material coordinate X of the node (MODEL.md §9; for small strain x − u).",
        ),
        col(
            "aniso_share",
            Unit::Dimensionless,
            "The node's anisotropic time share over the interval since the previous field row (MODEL.md §6.5; at t = 0, 1 − ξ).",
        ),
    ];
}

impl Described for IndexTail {
    const COLUMNS: &'static [Column] = &[
        Column {
            name: "completed",
            unit: None,
            description: "`true` when the run reached time.end_days.",
            kind: Kind::Boolean,
        },
        col("t_days", Unit::Day, "Time reached."),
        col(
            "phi_n",
            FRACTION,
            "Final probe proliferating cells φ_n, volume fraction.",
        ),
        col(
            "phi_v",
            FRACTION,
            "Final probe synthesising cells φ_v, volume fraction.",
        ),
        col(
            "phi_q",
            FRACTION,
            "Final probe quiescent cells φ_q, volume fraction.",
        ),
        col(
            "phi_ecm",
            FRACTION,
            "Final probe extracellular matrix φ_ECM, volume fraction.",
        ),
        col(
            "anisotropy_onset_probe_days",
            Unit::Day,
            "First time the probe is anisotropic (empty: never).",
        ),
        col(
            "peak_pressure",
            Unit::DynePerSquareCentimetre,
            "Largest |p| anywhere at any time.",
        ),
        text(
            "stop",
            "The solver's stop, in words (empty when completed).",
        ),
        text("sweep", "The sweep's identity."),
    ];
}

impl Described for SampleTail {
    const COLUMNS: &'static [Column] = &[
        col("t_days", Unit::Day, "Simulated time reached."),
        text(
            "stop",
            "The solver's stop on one line (empty when completed).",
        ),
        text("study", "The study's identity."),
    ];
}

impl Described for SobolRow {
    const COLUMNS: &'static [Column] = &[
        text("outcome", "The outcome."),
        text("key", "The factor's key."),
        col("first", INDEX, "First-order index S_i."),
        col("first_lo", INDEX, LO),
        col("first_hi", INDEX, HI),
        col("total", INDEX, "Total index S_T."),
        col("total_lo", INDEX, LO),
        col("total_hi", INDEX, HI),
        count("blocks_used", "Blocks the estimate used."),
        Column {
            name: "variance",
            unit: None,
            description: "The outcome's variance over the runs, in the square of the outcome's unit.",
            kind: Kind::Number,
        },
        col("first_sd", INDEX, "Bootstrap standard deviation of S_i."),
        col("total_sd", INDEX, "Bootstrap standard deviation of S_T."),
    ];
}

impl Described for MorrisRow {
    const COLUMNS: &'static [Column] = &[
        text("outcome", "The outcome."),
        text("key", "The factor's key."),
        Column {
            name: "mu_star",
            unit: None,
            description: "μ*, the mean absolute elementary effect, in the outcome's unit over the factor's.",
            kind: Kind::Number,
        },
        Column {
            name: "mu_star_lo",
            unit: None,
            description: "Its interval's lower end, in the outcome's unit over the factor's.",
            kind: Kind::Number,
        },
        Column {
            name: "mu_star_hi",
            unit: None,
            description: "Its interval's upper end, in the outcome's unit over the factor's.",
            kind: Kind::Number,
        },
        Column {
            name: "mu",
            unit: None,
            description: "μ, the mean elementary effect, in the outcome's unit over the factor's.",
            kind: Kind::Number,
        },
        Column {
            name: "sigma",
            unit: None,
            description: "σ, the elementary effects' standard deviation, in the outcome's unit over the factor's.",
            kind: Kind::Number,
        },
        count("effects", "Elementary effects used."),
        Column {
            name: "variance",
            unit: None,
            description: "The outcome's variance over the runs, in the square of the outcome's unit.",
            kind: Kind::Number,
        },
    ];
}

impl Described for PairRow {
    const COLUMNS: &'static [Column] = &[
        text("outcome", "The outcome."),
        text("key_i", "The first factor's key."),
        text("key_j", "The second factor's key."),
        col("second", INDEX, "Second-order index S_ij."),
        col("second_lo", INDEX, LO),
        col("second_hi", INDEX, HI),
        count("blocks_used", "Blocks the estimate used."),
    ];
}

impl Described for StateRow {
    const COLUMNS: &'static [Column] = &[
        text(
            "regime",
            "The switch regime, `Hr0Hc1` style (H_r and H_c held).",
        ),
        PHI_N,
        PHI_V,
        PHI_Q,
        PHI_ECM,
        col("phi_fl", FRACTION, "Fluid φ_fl = 1 − Σφ, volume fraction."),
        col(
            "r",
            Unit::Dimensionless,
            "The state's isotropy indicator r, a dimensionless strain (MODEL.md §6.1).",
        ),
        col(
            "r_bar",
            Unit::Dimensionless,
            "The threshold r̄ = `mechanics.isotropy_threshold`/μ, a dimensionless strain.",
        ),
        col(
            "lambda1_re",
            Unit::PerSecond,
            "The Jacobian's first eigenvalue, real part.",
        ),
        col("lambda1_im", Unit::PerSecond, "Its imaginary part."),
        col(
            "lambda2_re",
            Unit::PerSecond,
            "The second eigenvalue, real part.",
        ),
        col("lambda2_im", Unit::PerSecond, "Its imaginary part."),
        col(
            "lambda3_re",
            Unit::PerSecond,
            "The third eigenvalue, real part.",
        ),
        col("lambda3_im", Unit::PerSecond, "Its imaginary part."),
        col(
            "lambda4_re",
            Unit::PerSecond,
            "The fourth eigenvalue, real part.",
        ),
        col("lambda4_im", Unit::PerSecond, "Its imaginary part."),
        STABLE,
        SELF_CONSISTENT,
    ];
}

impl Described for BranchTail {
    const COLUMNS: &'static [Column] = &[
        PHI_N,
        PHI_V,
        PHI_Q,
        PHI_ECM,
        col(
            "max_re_lambda",
            Unit::PerSecond,
            "The largest real part of the Jacobian's eigenvalues.",
        ),
        col(
            "max_re_lambda_im",
            Unit::PerSecond,
            "The imaginary part of that eigenvalue.",
        ),
        STABLE,
        SELF_CONSISTENT,
        text(
            "event",
            "The event located at this point (`fold`, `hopf`, `branch`, `switch(H_r)`, `switch(H_c)`, `boundary(trivial)`), empty for a plain point.",
        ),
    ];
}

/// The columns of a sweep's `index.csv` before the varied keys.
pub const INDEX_LEAD: &[Column] = &[text("folder", "The run's folder inside the sweep's.")];

/// The columns of a study's `samples.csv` before the factors.
pub const SAMPLE_LEAD: &[Column] = &[count("run", "The row of the design (0, 1, …).")];

/// The columns of `branches.csv` before the continued key.
pub const BRANCH_LEAD: &[Column] = &[
    count("branch", "The branch's number."),
    text("regime", "Its switch regime (H_r and H_c held)."),
];

/// One field of a table's schema in `datapackage.json`: a [`Column`], or a column named by
/// a parameter key or an outcome.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Field {
    /// Its name in the header.
    pub name: String,
    /// Its Table Schema type.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// What it is.
    pub description: String,
    /// Its unit ([`unit_text`]), absent for text and flags.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// The words that mean true, for a flag not spelled `true`.
    #[serde(rename = "trueValues", skip_serializing_if = "Option::is_none")]
    pub true_values: Option<[&'static str; 1]>,
    /// The words that mean false.
    #[serde(rename = "falseValues", skip_serializing_if = "Option::is_none")]
    pub false_values: Option<[&'static str; 1]>,
}

impl Field {
    /// A field of `kind` with `unit`.
    pub fn new(name: &str, kind: Kind, unit: Option<String>, description: &str) -> Self {
        let yes_no = kind == Kind::YesNo;
        Self {
            name: name.to_string(),
            kind: kind.table_schema(),
            description: description.to_string(),
            unit,
            true_values: yes_no.then_some(["yes"]),
            false_values: yes_no.then_some(["no"]),
        }
    }

    /// The field of a declared column.
    pub fn of(c: &Column) -> Self {
        Self::new(c.name, c.kind, c.unit_text(), c.description)
    }

    /// The column named by the parameter `key`, holding `what` (`"the run's value"`): its
    /// unit, type and meaning from the parameter schema; text without a unit for a name
    /// that is no key.
    pub fn key(key: &str, what: &str) -> Self {
        match schema::doc(key) {
            Some(d) => {
                let kind = match d.slot {
                    Slot::Real { .. } => Kind::Number,
                    Slot::Count { .. } => Kind::Integer,
                    Slot::Choice { .. } => Kind::String,
                };
                let unit = match kind {
                    Kind::String => None,
                    _ => unit_text(d.unit.cgs()),
                };
                Self::new(key, kind, unit, &format!("`{key}`, {what}: {}.", d.meaning))
            }
            None => Self::new(key, Kind::String, None, &format!("`{key}`, {what}.")),
        }
    }
}

/// The fields of the row struct `T`.
pub fn fields<T: Described>() -> Vec<Field> {
    T::COLUMNS.iter().map(Field::of).collect()
}

/// The fields of `columns`.
pub fn fields_of(columns: &[Column]) -> Vec<Field> {
    columns.iter().map(Field::of).collect()
}

/// The fields of a sweep's `index.csv` varying `keys`.
pub fn index_fields<K: AsRef<str>>(keys: &[K]) -> Vec<Field> {
    index_fields_with(keys, Vec::new())
}

/// The fields of a sweep's `index.csv` varying `keys` with the per-day columns `days`
/// after them (`--outcome-days`).
pub fn index_fields_with<K: AsRef<str>>(keys: &[K], days: Vec<Field>) -> Vec<Field> {
    let mut out = fields_of(INDEX_LEAD);
    out.extend(
        keys.iter()
            .map(|k| Field::key(k.as_ref(), "the run's value")),
    );
    out.extend(days);
    out.extend(fields::<IndexTail>());
    out
}

/// The fields of `branches.csv` continuing `key`.
pub fn branch_fields(key: &str) -> Vec<Field> {
    let mut out = fields_of(BRANCH_LEAD);
    out.push(Field::key(key, "the continued key's value"));
    out.extend(fields::<BranchTail>());
    out
}

/// One CSV file of a folder, for [`package_json`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Table {
    /// Its file name in the folder (`probe.csv`).
    pub path: &'static str,
    /// Its columns, in header order.
    pub fields: Vec<Field>,
}

/// The `datapackage.json` of a folder: the Data Package `name` (lower case, `-`) whose
/// resources are `tables`, each a CSV file with its Table Schema (an empty field is a
/// missing value).
pub fn package_json(name: &str, title: &str, tables: &[Table]) -> io::Result<Vec<u8>> {
    #[derive(Serialize)]
    struct Package<'a> {
        profile: &'static str,
        name: &'a str,
        title: &'a str,
        resources: Vec<Resource<'a>>,
    }
    #[derive(Serialize)]
    struct Resource<'a> {
        name: &'a str,
        path: &'a str,
        profile: &'static str,
        format: &'static str,
        mediatype: &'static str,
        encoding: &'static str,
        schema: TableSchema<'a>,
    }
    #[derive(Serialize)]
    struct TableSchema<'a> {
        fields: &'a [Field],
        #[serde(rename = "missingValues")]
        missing_values: [&'static str; 1],
    }
    let package = Package {
        profile: "tabular-data-package",
        name,
        title,
        resources: tables
            .iter()
            .map(|t| Resource {
                name: t.path.strip_suffix(".csv").unwrap_or(t.path),
                path: t.path,
                profile: "tabular-data-resource",
                format: "csv",
                mediatype: "text/csv",
                encoding: "utf-8",
                schema: TableSchema {
                    fields: &t.fields,
                    missing_values: [""],
                },
            })
            .collect(),
    };
    let mut text = serde_json::to_vec_pretty(&package).map_err(io::Error::other)?;
    text.push(b'\n');
    Ok(text)
}

/// The `datapackage.json` of a run's folder: `probe.csv` and `fields.csv`.
pub fn run_package() -> io::Result<Vec<u8>> {
    use super::names::{FIELDS_CSV, PROBE_CSV};
    package_json(
        "poromix-run",
        "A poromix run",
        &[
            Table {
                path: PROBE_CSV,
                fields: fields::<ProbeRow>(),
            },
            Table {
                path: FIELDS_CSV,
                fields: fields::<FieldsRow>(),
            },
        ],
    )
}

/// The `datapackage.json` of a sweep's folder varying `keys`, with the per-day columns
/// `days` (`--outcome-days`): `index.csv`.
pub fn sweep_package<K: AsRef<str>>(keys: &[K], days: Vec<Field>) -> io::Result<Vec<u8>> {
    package_json(
        "poromix-sweep",
        "A poromix sweep",
        &[Table {
            path: super::names::INDEX_CSV,
            fields: index_fields_with(keys, days),
        }],
    )
}

/// The `datapackage.json` of `steady`'s folder: `states.csv` and, continuing a key,
/// `branches.csv`.
pub fn steady_package(continued: Option<&str>) -> io::Result<Vec<u8>> {
    use super::names::{BRANCHES_CSV, STATES_CSV};
    let mut tables = vec![Table {
        path: STATES_CSV,
        fields: fields::<StateRow>(),
    }];
    if let Some(key) = continued {
        tables.push(Table {
            path: BRANCHES_CSV,
            fields: branch_fields(key),
        });
    }
    package_json("poromix-steady", "poromix steady states", &tables)
}

#[cfg(test)]
mod tests {
    use super::super::rows::{self, columns};
    use super::*;
    use serde::de::DeserializeOwned;

    fn names<T: Described + DeserializeOwned>() -> (Vec<&'static str>, &'static [&'static str]) {
        (T::COLUMNS.iter().map(|c| c.name).collect(), columns::<T>())
    }

    /// Every row struct declares its header's columns, in order, each described, every
    /// number with a unit but the variances and effects (in their outcome's units).
    #[test]
    fn the_declared_columns_are_the_headers() {
        macro_rules! check {
            ($($t:ty),*) => {$(
                let (declared, header) = names::<$t>();
                assert_eq!(declared, header, "{}", stringify!($t));
                for c in <$t as Described>::COLUMNS {
                    assert!(!c.description.is_empty(), "{}", c.name);
                    let per_outcome = c.description.contains("the outcome's unit");
                    match c.kind {
                        Kind::Number | Kind::Integer => {
                            assert_eq!(c.unit_text().is_some(), !per_outcome, "{}", c.name)
                        }
                        _ => assert!(c.unit.is_none(), "{}", c.name),
                    }
                }
            )*};
        }
        check!(
            ProbeRow, FieldsRow, IndexTail, SampleTail, SobolRow, MorrisRow, PairRow, StateRow,
            BranchTail
        );
        let varied: Vec<String> = index_fields(&["cells.k_g"])
            .into_iter()
            .map(|f| f.name)
            .collect();
        assert_eq!(varied, rows::index_columns(&["cells.k_g"]));
        let continued: Vec<String> = branch_fields("cells.k_g")
            .into_iter()
            .map(|f| f.name)
            .collect();
        assert_eq!(continued, rows::branch_columns("cells.k_g"));
    }

    #[test]
    fn units_are_plain_text() {
        assert_eq!(R.unit_text().as_deref(), Some("1"));
        assert_eq!(C.unit_text().as_deref(), Some("g/cm^3"));
        assert_eq!(P.unit_text().as_deref(), Some("dyne/cm^2"));
        assert_eq!(T_DAYS.unit_text().as_deref(), Some("d"));
        assert_eq!(
            unit_text(Unit::GagRate.cgs()).as_deref(),
            Some("cm^6/(cell s g)")
        );
        assert_eq!(unit_text(Unit::Choice.cgs()), None);
        for k in schema::KEYS {
            if let Some(u) = unit_text(k.unit.cgs()) {
                assert!(u.is_ascii(), "{}: {u}", k.key);
            }
        }
        let k = Field::key("cells.k_g", "the run's value");
        assert_eq!((k.kind, k.unit.as_deref()), ("number", Some("1/s")));
        let n = Field::key("domain.elements", "the run's value");
        assert_eq!((n.kind, n.unit.as_deref()), ("integer", Some("1")));
        let choice = Field::key("mechanics.kinematics", "the run's value");
        assert_eq!((choice.kind, choice.unit), ("string", None));
    }

    #[test]
    fn a_package_lists_its_tables() {
        let v: serde_json::Value =
            serde_json::from_slice(&steady_package(Some("cells.k_g")).unwrap()).unwrap();
        assert_eq!(v["profile"], "tabular-data-package");
        let r = &v["resources"];
        assert_eq!(r[0]["path"], "states.csv");
        assert_eq!(r[1]["name"], "branches");
        let f = &r[1]["schema"]["fields"];
        assert_eq!(f[2]["name"], "cells.k_g");
        assert_eq!(f[10]["name"], "self_consistent");
        assert_eq!(f[10]["trueValues"][0], "yes");
        assert_eq!(r[1]["schema"]["missingValues"][0], "");
    }
}
