//! The figures of `poromix figure`: a run's probe over time, its profiles on chosen days,
//! a kymograph of a field over t and X, and a sweep's runs coloured by the varied key;
//! measured data drawn over the model with error bars. Each is a [`Chart`] or a [`Map`]
//! of [`crate::plot::figure`], drawn in any [`crate::plot::figure::Style`].

use crate::model::measurements::{Measurement, Sum};
use crate::model::statement::Place;
use crate::plot::axes::{Axis, Scale};
use crate::plot::figure::{
    Chart, ColourBar, Colouring, Curve, Dash, Map, Mark, Measured, PALETTE, range, spanning,
};
use crate::study::measured::{RunData, field_columns};
use std::fmt;

/// Why a figure was not drawn.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FigureError(pub String);

impl fmt::Display for FigureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for FigureError {}

/// The fractions, the default fields of a probe and a profiles figure.
pub fn fractions() -> Vec<Sum> {
    ["phi_n", "phi_v", "phi_q", "phi_ecm"]
        .iter()
        .map(|n| Sum::parse(n).expect("a measurable column"))
        .collect()
}

/// The unit shared by `fields`, or an error naming the two that differ.
fn shared_unit(fields: &[Sum]) -> Result<&'static str, FigureError> {
    let unit = fields.first().map_or("1", Sum::unit);
    match fields.iter().find(|f| f.unit() != unit) {
        Some(other) => Err(FigureError(format!(
            "--fields {} and {} have different units ({unit}, {}): draw one figure per unit",
            fields[0].name(),
            other.name(),
            other.unit()
        ))),
        None => Ok(unit),
    }
}

/// The y title of `fields` in `unit`: the symbol of one, "volume fraction" for several
/// fractions, else their symbols.
fn y_title(fields: &[Sum], unit: &str) -> (String, String) {
    let name = if fields.len() == 1 {
        fields[0].symbol()
    } else if unit == "1"
        && fields
            .iter()
            .all(|f| f.names().iter().all(|n| n.starts_with("phi_")))
    {
        "volume fraction".to_string()
    } else {
        fields
            .iter()
            .map(Sum::symbol)
            .collect::<Vec<_>>()
            .join(", ")
    };
    (name, unit.to_string())
}

/// The legend label of a quantity at a place (the place only when not the probe).
fn label(q: &Sum, place: &Place) -> String {
    match place {
        Place::Probe => q.symbol(),
        Place::At(x) => format!("{} at X = {x} cm", q.symbol()),
        p => format!("{} ({})", q.symbol(), p.name()),
    }
}

/// The mark of a run that stopped before its end.
fn stop_mark(run: &RunData) -> Option<Mark> {
    run.summary.stop.as_ref().map(|s| Mark {
        x: s.t_days,
        note: format!("solver stopped, day {:.2}", s.t_days),
    })
}

/// The measurements of `data` not inside `run` (a day past its last row): an error naming
/// the first, by its line.
fn check_days(run: &RunData, data: &[Measurement], path: &str) -> Result<(), FigureError> {
    let last = run.last_day();
    match data.iter().find(|m| m.day > last + 1e-9) {
        Some(m) => Err(FigureError(format!(
            "{path}:{}: day {} is after the run's last day {}",
            m.line,
            m.day,
            short_day(last)
        ))),
        None => Ok(()),
    }
}

/// The time axis of a run: 0 to its planned end (its last day if later).
fn time_axis(run: &RunData) -> Axis {
    let end = run.summary.parameters.time.end_days.max(run.last_day());
    Axis::linear(0.0, if end > 0.0 { end } else { 1.0 })
}

/// `fields` at the probe over time, one line style each, with `data` (any place) drawn over
/// curves of the quantities it measures.
pub fn probe(
    run: &RunData,
    fields: &[Sum],
    data: &[Measurement],
    data_path: &str,
) -> Result<Chart, FigureError> {
    check_days(run, data, data_path)?;
    let mut series: Vec<(Sum, Place)> = fields.iter().map(|f| (f.clone(), Place::Probe)).collect();
    for m in data {
        let key = (m.quantity.clone(), m.place);
        if !series.contains(&key) {
            series.push(key);
        }
    }
    let all: Vec<Sum> = series.iter().map(|(q, _)| q.clone()).collect();
    let unit = shared_unit(&all)?;
    let mut curves = Vec::new();
    let mut measured = Vec::new();
    for (k, (q, place)) in series.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        curves.push(Curve {
            label: label(q, place),
            points: run.series(q, place),
            colour,
            dash: Dash::nth(k),
        });
        let points: Vec<(f64, f64, f64)> = data
            .iter()
            .filter(|m| m.quantity == *q && m.place == *place)
            .map(|m| (m.day, m.value, m.sigma))
            .collect();
        if !points.is_empty() {
            measured.push(Measured {
                label: format!("{}, measured", label(q, place)),
                points,
                colour,
            });
        }
    }
    let y = value_axis(&curves, &measured)?;
    Ok(Chart {
        title: None,
        x_title: ("t".into(), "d".into()),
        y_title: y_title(&all, unit),
        x: time_axis(run),
        y,
        curves,
        measured,
        colour_bar: None,
        marks: stop_mark(run).into_iter().collect(),
    })
}

/// The y axis over every curve's and point's values (± σ).
fn value_axis(curves: &[Curve], measured: &[Measured]) -> Result<Axis, FigureError> {
    let values = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.1))
        .chain(
            measured
                .iter()
                .flat_map(|m| m.points.iter().flat_map(|p| [p.1 - p.2, p.1 + p.2])),
        );
    range(values, false).ok_or_else(|| FigureError("nothing finite to draw".into()))
}

/// The field times nearest `days` (each at most half a field interval away), in order.
fn nearest_frames(run: &RunData, days: &[f64]) -> Result<Vec<usize>, FigureError> {
    let frames = run.frames();
    if frames.is_empty() {
        return Err(FigureError(format!(
            "{}: fields.csv has no rows",
            run.folder.display()
        )));
    }
    let gap = if frames.len() > 1 {
        frames[1].0 - frames[0].0
    } else {
        f64::INFINITY
    };
    days.iter()
        .map(|&d| {
            let (k, t) = frames
                .iter()
                .enumerate()
                .map(|(k, (t, _))| (k, *t))
                .min_by(|a, b| (a.1 - d).abs().total_cmp(&(b.1 - d).abs()))
                .expect("frames");
            if (t - d).abs() <= 0.5 * gap + 1e-9 {
                Ok(k)
            } else {
                Err(FigureError(format!(
                    "--show-days {d}: the run's field times are 0 to {:.4} days",
                    frames.last().map_or(0.0, |f| f.0)
                )))
            }
        })
        .collect()
}

/// `fields` over the reference position X on `days` (default: four field times from the
/// start to the last), colour by day, line style by field; measurements at a position X on
/// a shown day are drawn at X.
pub fn profiles(
    run: &RunData,
    fields: &[Sum],
    days: &[f64],
    data: &[Measurement],
    data_path: &str,
) -> Result<Chart, FigureError> {
    check_days(run, data, data_path)?;
    let unit = shared_unit(fields)?;
    let frames = run.frames();
    let days: Vec<f64> = if days.is_empty() {
        let last = frames.last().map_or(0.0, |f| f.0);
        (0..4).map(|k| last * k as f64 / 3.0).collect()
    } else {
        days.to_vec()
    };
    let shown = nearest_frames(run, &days)?;
    let mut curves = Vec::new();
    let mut measured = Vec::new();
    let colours = day_colours(shown.len());
    for (j, &k) in shown.iter().enumerate() {
        let (t, rows) = frames[k];
        for (i, q) in fields.iter().enumerate() {
            curves.push(Curve {
                label: String::new(),
                points: rows
                    .iter()
                    .map(|r| (r.x_material_cm, q.of(&field_columns(r))))
                    .collect(),
                colour: colours[j],
                dash: Dash::nth(i),
            });
        }
        let gap = if frames.len() > 1 {
            frames[1].0 - frames[0].0
        } else {
            f64::INFINITY
        };
        let points: Vec<(f64, f64, f64)> = data
            .iter()
            .filter(|m| (m.day - t).abs() <= 0.5 * gap && fields.contains(&m.quantity))
            .filter_map(|m| match m.place {
                Place::At(x) => Some((x, m.value, m.sigma)),
                Place::Wall => Some((0.0, m.value, m.sigma)),
                Place::Fluid => Some((run.length_cm(), m.value, m.sigma)),
                Place::Probe => Some((0.5 * run.length_cm(), m.value, m.sigma)),
                _ => None,
            })
            .collect();
        if !points.is_empty() {
            measured.push(Measured {
                label: format!("measured, day {}", short_day(t)),
                points,
                colour: colours[j],
            });
        }
        // The day's legend line.
        curves.push(Curve {
            label: format!("day {}", short_day(t)),
            points: Vec::new(),
            colour: colours[j],
            dash: Dash::Solid,
        });
    }
    if fields.len() > 1 {
        for (i, q) in fields.iter().enumerate() {
            curves.push(Curve {
                label: q.symbol(),
                points: Vec::new(),
                colour: (0, 0, 0),
                dash: Dash::nth(i),
            });
        }
    }
    let y = value_axis(&curves, &measured)?;
    let x_end = run
        .fields
        .iter()
        .map(|r| r.x_material_cm)
        .fold(0.0, f64::max);
    Ok(Chart {
        title: None,
        x_title: ("X".into(), "cm".into()),
        y_title: y_title(fields, unit),
        x: Axis::linear(0.0, if x_end > 0.0 { x_end } else { 1.0 }),
        y,
        curves,
        measured,
        colour_bar: None,
        marks: Vec::new(),
    })
}

/// A day as written in a legend (`12.5`, `30`).
fn short_day(t: f64) -> String {
    let s = format!("{t:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// `n` colours of the palette for days, in order (black last, as the latest).
fn day_colours(n: usize) -> Vec<(u8, u8, u8)> {
    (0..n).map(|k| PALETTE[k % PALETTE.len()]).collect()
}

/// `field` over t (horizontal) and X (vertical, the wall at the bottom): ξ in its two
/// classes, anything else on a colour bar; measurements of `field` at a position (X, the
/// wall, the fluid or the probe) drawn at (day, X) in their value's colour.
pub fn kymograph(
    run: &RunData,
    field: &Sum,
    data: &[Measurement],
    data_path: &str,
) -> Result<Map, FigureError> {
    check_days(run, data, data_path)?;
    let mut measured = Vec::new();
    for m in data {
        if m.quantity != *field {
            return Err(FigureError(format!(
                "{data_path}:{}: a kymograph of {} draws measurements of {} only; this line is {}",
                m.line,
                field.name(),
                field.name(),
                m.quantity.name()
            )));
        }
        let x = match m.place {
            Place::At(x) => x,
            Place::Wall => 0.0,
            Place::Fluid => run.length_cm(),
            Place::Probe => 0.5 * run.length_cm(),
            other => {
                return Err(FigureError(format!(
                    "{data_path}:{}: a kymograph draws a measurement at a position (X, wall, fluid, probe), not at `{}`",
                    m.line,
                    other.name()
                )));
            }
        };
        measured.push((m.day, x, m.value));
    }
    let frames = run.frames();
    if frames.is_empty() {
        return Err(FigureError(format!(
            "{}: fields.csv has no rows",
            run.folder.display()
        )));
    }
    let time = time_axis(run);
    let x_end = run
        .fields
        .iter()
        .map(|r| r.x_material_cm)
        .fold(0.0, f64::max);
    // Row by row (node by node), so that equal colours along t merge into one rectangle.
    let nodes = frames.iter().map(|(_, rows)| rows.len()).min().unwrap_or(0);
    let mut cells = Vec::new();
    for i in 0..nodes {
        for (k, (t, rows)) in frames.iter().enumerate() {
            let t1 = frames.get(k + 1).map_or_else(
                || {
                    if k > 0 {
                        t + (t - frames[k - 1].0)
                    } else {
                        time.hi
                    }
                },
                |f| f.0,
            );
            let x = rows[i].x_material_cm;
            let lo = if i == 0 {
                0.0
            } else {
                0.5 * (x + rows[i - 1].x_material_cm)
            };
            let hi = rows.get(i + 1).map_or(x, |n| 0.5 * (x + n.x_material_cm));
            cells.push([
                *t,
                t1.min(time.hi),
                lo,
                hi,
                field.of(&field_columns(&rows[i])),
            ]);
        }
    }
    let colouring = if field.names() == ["xi"] {
        Colouring::xi()
    } else {
        Colouring::bar_over(&cells, (field.symbol(), field.unit().to_string()))
            .ok_or_else(|| FigureError("nothing finite to draw".into()))?
    };
    Ok(Map {
        title: None,
        x_title: ("t".into(), "d".into()),
        y_title: ("X".into(), "cm".into()),
        x: time,
        y: Axis::linear(0.0, if x_end > 0.0 { x_end } else { 1.0 }),
        cells,
        colouring,
        measured,
        marks: stop_mark(run).into_iter().collect(),
    })
}

/// A sweep's runs: `field` at the probe over time, one curve per run coloured by its value
/// of `key` (on a log colour bar when the values are positive and span a decade or more),
/// with `data` (probe measurements of `field`) over them. Runs that stopped are drawn to
/// where they stopped, grey, with their own legend line.
pub fn sweep(
    runs: &[(f64, RunData)],
    key: &str,
    key_unit: &str,
    field: &Sum,
    data: &[Measurement],
) -> Result<Chart, FigureError> {
    let values: Vec<f64> = runs.iter().map(|(v, _)| *v).collect();
    let positive = values.iter().all(|v| *v > 0.0);
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    if runs.is_empty() || lo.is_nan() || hi.is_nan() {
        return Err(FigureError("the sweep has no finished run".into()));
    }
    let log = positive && hi / lo >= 10.0;
    let axis = spanning(lo, hi, if log { Scale::Log } else { Scale::Linear });
    let bar = ColourBar {
        title: (key.to_string(), key_unit.to_string()),
        axis,
    };
    let mut curves = Vec::new();
    let mut stopped = 0;
    let mut end: f64 = 0.0;
    for (v, run) in runs {
        end = end.max(time_axis(run).hi);
        let done = run.summary.completed;
        stopped += usize::from(!done);
        curves.push(Curve {
            label: String::new(),
            points: run.series(field, &Place::Probe),
            colour: if done {
                bar.colour(*v)
            } else {
                (150, 150, 150)
            },
            dash: if done { Dash::Solid } else { Dash::Dotted },
        });
    }
    if stopped > 0 {
        curves.push(Curve {
            label: format!("{stopped} of {} runs stopped early", runs.len()),
            points: Vec::new(),
            colour: (150, 150, 150),
            dash: Dash::Dotted,
        });
    }
    let points: Vec<(f64, f64, f64)> = data
        .iter()
        .filter(|m| m.quantity == *field && m.place == Place::Probe)
        .map(|m| (m.day, m.value, m.sigma))
        .collect();
    if let Some(m) = data
        .iter()
        .find(|m| !(m.quantity == *field && m.place == Place::Probe))
    {
        return Err(FigureError(format!(
            "data line {}: a sweep figure draws {} at the probe; this line is {} at {}",
            m.line,
            field.name(),
            m.quantity.name(),
            m.place.name()
        )));
    }
    let measured = if points.is_empty() {
        Vec::new()
    } else {
        vec![Measured {
            label: "measured".into(),
            points,
            colour: (0, 0, 0),
        }]
    };
    let y = value_axis(&curves, &measured)?;
    Ok(Chart {
        title: None,
        x_title: ("t".into(), "d".into()),
        y_title: (field.symbol(), field.unit().to_string()),
        x: Axis::linear(0.0, if end > 0.0 { end } else { 1.0 }),
        y,
        curves,
        measured,
        colour_bar: Some(bar),
        marks: Vec::new(),
    })
}
