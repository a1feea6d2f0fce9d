//! The CSV files of a run (`probe.csv`, `fields.csv`, rows [`ProbeRow`] and [`FieldsRow`]),
//! accumulated snapshot by snapshot.
//! [`RunFiles`] is a whole run's output set, streamed into a staged set
//! ([`crate::artifacts::atomic::Staged`]) as the run goes and committed all at once, so an
//! interrupted run never leaves a truncated or mixed set.

use crate::artifacts::atomic::Staged;
use crate::artifacts::lock::Lock;
use crate::artifacts::names::{DATAPACKAGE_JSON, FIELDS_CSV, PROBE_CSV, SUMMARY_JSON};
use crate::artifacts::rows::{FieldsRow, ProbeRow, TextRows};
use crate::artifacts::schema;
use crate::sim::{Observer, Snapshot, aniso_share};
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// The steps at which full fields are kept: every `stride` steps from t = 0, with
/// stride = round(H/Δt) ≥ 1 for fields every H hours. The grid lives on step indices, so
/// every field time is a step time and none goes missing to rounding; when H is not a
/// multiple of Δt the spacing is the nearest multiple ([`FieldGrid::spacing_hours`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldGrid {
    /// Steps between two field times, ≥ 1.
    pub stride: u64,
}

impl FieldGrid {
    /// Fields every `every_hours` on a run of steps of `dt_hours` (both > 0).
    pub fn new(every_hours: f64, dt_hours: f64) -> Self {
        let ratio = (every_hours / dt_hours).round();
        Self {
            // NaN and values below 1 give 1; a ratio beyond u64 saturates.
            stride: if ratio >= 1.0 { ratio as u64 } else { 1 },
        }
    }

    /// True when step `step` (0 = t = 0) is a field time.
    pub fn contains(&self, step: u64) -> bool {
        step.is_multiple_of(self.stride)
    }

    /// The spacing of the field times, hours, for steps of `dt_hours`.
    pub fn spacing_hours(&self, dt_hours: f64) -> f64 {
        self.stride as f64 * dt_hours
    }
}

impl Default for FieldGrid {
    /// Every step.
    fn default() -> Self {
        Self { stride: 1 }
    }
}

/// Rows of CSV text kept in memory before a spilling recorder moves them to its
/// temporary files, bytes.
pub const SPILL_BYTES: usize = 1 << 20;

/// Anonymous temporary files (deleted by the system however the program ends) that hold
/// the rows a [`Recorder::spilling`] recorder no longer keeps in memory.
#[derive(Debug)]
struct Spill {
    probe: BufWriter<File>,
    fields: BufWriter<File>,
}

/// Accumulates the rows of `probe.csv` and `fields.csv`.
#[derive(Debug)]
pub struct Recorder {
    grid: FieldGrid,
    spill: Option<Spill>,
    /// Set when spilled rows could not all be written (they cannot be saved any more).
    lost_rows: bool,
    probe: TextRows,
    fields: TextRows,
    probe_rows: usize,
    field_times: usize,
    /// The time of the last field row, days, and each node's anisotropic time then.
    last_field: Option<(f64, Vec<f64>)>,
}

impl Recorder {
    /// A recorder that keeps full fields on `grid`.
    pub fn new(grid: FieldGrid) -> Self {
        Self {
            grid,
            spill: None,
            lost_rows: false,
            probe: TextRows::new::<ProbeRow>(),
            fields: TextRows::new::<FieldsRow>(),
            probe_rows: 0,
            field_times: 0,
            last_field: None,
        }
    }

    /// A recorder whose memory stays bounded however long the run: past [`SPILL_BYTES`]
    /// of text its rows move to anonymous temporary files, and [`Self::write_csvs`] copies
    /// them back out. (Without temporary files it keeps everything in memory.)
    pub fn spilling(grid: FieldGrid) -> Self {
        let spill = tempfile::tempfile().and_then(|p| {
            Ok(Spill {
                probe: BufWriter::new(p),
                fields: BufWriter::new(tempfile::tempfile()?),
            })
        });
        Self {
            spill: spill.ok(),
            ..Self::new(grid)
        }
    }

    /// Rows of `probe.csv` so far (without the header).
    pub fn probe_rows(&self) -> usize {
        self.probe_rows
    }

    /// Times at which `fields.csv` holds every node, so far.
    pub fn field_times(&self) -> usize {
        self.field_times
    }

    /// Appends the probe row of `s`, and every node of `s` when on the field grid.
    pub(crate) fn record(&mut self, s: &Snapshot) {
        self.probe.push(probe_row(s));
        self.probe_rows += 1;
        if self.grid.contains(s.step) {
            for row in field_rows(s, &mut self.last_field) {
                self.fields.push(row);
            }
            self.field_times += 1;
        }
        if self.buffered_bytes() > SPILL_BYTES
            && let Some(spill) = self.spill.as_mut()
        {
            let (probe, fields) = (&mut spill.probe, &mut spill.fields);
            let moved = probe
                .write_all(self.probe.bytes())
                .and_then(|()| fields.write_all(self.fields.bytes()));
            match moved {
                Ok(()) => {
                    self.probe.clear();
                    self.fields.clear();
                }
                // A temporary file that cannot take more (a full disk): its rows are
                // incomplete, so the recorder says so at write time instead of writing
                // files with rows missing.
                Err(_) => {
                    self.spill = None;
                    self.lost_rows = true;
                }
            }
        }
    }

    /// Bytes of CSV text held (the rows not yet drained).
    pub(crate) fn buffered_bytes(&self) -> usize {
        self.probe.bytes().len() + self.fields.bytes().len()
    }

    /// Writes the rows held so far (the headers first, on the first call) to `probe` and
    /// `fields` and forgets them, keeping the buffers' capacity.
    pub(crate) fn drain_into(
        &mut self,
        probe: &mut impl Write,
        fields: &mut impl Write,
    ) -> io::Result<()> {
        probe.write_all(self.probe.bytes())?;
        fields.write_all(self.fields.bytes())?;
        self.probe.clear();
        self.fields.clear();
        Ok(())
    }

    /// Writes `probe.csv`, `fields.csv` and their `datapackage.json` into the set `staged`.
    pub fn write_csvs(&mut self, staged: &Staged) -> io::Result<()> {
        if self.lost_rows {
            return Err(io::Error::other(
                "the run's temporary files could not take every row (is the disk full?)",
            ));
        }
        let (probe, fields) = match self.spill.as_mut() {
            Some(s) => (Some(&mut s.probe), Some(&mut s.fields)),
            None => (None, None),
        };
        copy_rows(staged.file(PROBE_CSV)?, probe, self.probe.bytes())?;
        copy_rows(staged.file(FIELDS_CSV)?, fields, self.fields.bytes())?;
        staged.write(DATAPACKAGE_JSON, &schema::run_package()?)
    }
}

/// The `probe.csv` row of `s`.
pub(crate) fn probe_row(s: &Snapshot) -> ProbeRow {
    let p = &s.probe;
    ProbeRow {
        t_days: s.t_days,
        phi_n: p.phi[0],
        phi_v: p.phi[1],
        phi_q: p.phi[2],
        phi_ecm: p.phi[3],
        phi_fl: p.phi_fl,
        c: p.c,
        p: p.p,
        u: p.u,
        r: p.r,
        xi: p.xi,
    }
}

/// The `fields.csv` rows of `s`, every node, each with its anisotropic time share since
/// `last` (the previous field row's time and the nodes' anisotropic days then; `None` at
/// the first), which becomes `s`'s.
pub(crate) fn field_rows(s: &Snapshot, last: &mut Option<(f64, Vec<f64>)>) -> Vec<FieldsRow> {
    let (t0, a0) = last
        .take()
        .unwrap_or_else(|| (s.t_days, s.anisotropic_days.clone()));
    let rows = (0..s.x.len())
        .map(|i| FieldsRow {
            t_days: s.t_days,
            x_cm: s.x[i],
            u: s.u[i],
            p: s.p[i],
            c: s.c[i],
            phi_n: s.phi[0][i],
            phi_v: s.phi[1][i],
            phi_q: s.phi[2][i],
            phi_ecm: s.phi[3][i],
            phi_fl: s.phi_fl[i],
            r: s.r[i],
            xi: s.xi[i],
            x_material_cm: s.x_material[i],
            aniso_share: aniso_share(
                t0,
                a0[i],
                s.t_days,
                s.anisotropic_days[i],
                f64::from(1 - s.xi[i]),
            ),
        })
        .collect();
    let mut a = a0;
    a.clone_from(&s.anisotropic_days);
    *last = Some((s.t_days, a));
    rows
}

/// Writes the rows spilled to `spilled` (if any) and then `tail` to `to`.
fn copy_rows(mut to: File, spilled: Option<&mut BufWriter<File>>, tail: &[u8]) -> io::Result<()> {
    use std::io::{Seek, SeekFrom};
    if let Some(w) = spilled {
        w.flush()?;
        let f = w.get_mut();
        let end = f.stream_position()?;
        f.seek(SeekFrom::Start(0))?;
        io::copy(&mut io::Read::take(&mut *f, end), &mut to)?;
        f.seek(SeekFrom::Start(end))?;
    }
    to.write_all(tail)
}

impl Observer for Recorder {
    fn observe(&mut self, s: &Snapshot) -> io::Result<()> {
        self.record(s);
        Ok(())
    }
}

/// CSV text a [`CsvStream`] holds in memory before it drains it to its files, bytes.
pub(crate) const CSV_BUFFER_BYTES: usize = 1 << 20;

/// The observer that streams a run into its [`RunFiles`]: rows are recorded on the
/// [`FieldGrid`] and drained to the temporary files every [`CSV_BUFFER_BYTES`] and at the
/// end, so memory stays bounded however long the run.
#[derive(Debug)]
pub(crate) struct CsvStream {
    files: RunFiles,
    recorder: Recorder,
}

impl CsvStream {
    /// Streams into `files`, full fields on `grid`.
    pub fn new(files: RunFiles, grid: FieldGrid) -> Self {
        Self {
            files,
            recorder: Recorder::new(grid),
        }
    }

    /// The files, every row drained, for [`RunFiles::commit`].
    pub(crate) fn into_files(mut self) -> io::Result<RunFiles> {
        self.files.drain(&mut self.recorder)?;
        Ok(self.files)
    }
}

impl Observer for CsvStream {
    fn observe(&mut self, s: &Snapshot) -> io::Result<()> {
        self.recorder.record(s);
        if self.recorder.buffered_bytes() > CSV_BUFFER_BYTES {
            self.files.drain(&mut self.recorder)?;
        }
        Ok(())
    }
}

/// A run's output set in `dir`, all or nothing. Created before the run computes (so an
/// unwritable or locked folder fails at once), it holds the folder's lock (beside it,
/// [`Lock::beside`]), streams `probe.csv` and `fields.csv` into the set's fresh sibling
/// folder ([`Staged`]), and [`RunFiles::commit`] adds `summary.json` and swaps the whole
/// set into place: a reader sees the previous complete set or this one. Dropped without a
/// commit (an error, a panic), it leaves the folder as it found it.
#[derive(Debug)]
pub struct RunFiles {
    staged: Staged,
    probe: BufWriter<File>,
    fields: BufWriter<File>,
    _lock: Lock,
}

impl RunFiles {
    /// Takes the lock of `dir` (refusing a folder another command is writing into) and
    /// opens the set's files.
    pub fn create(dir: &Path) -> io::Result<Self> {
        let lock = Lock::beside(dir)?;
        let staged = Staged::create(dir, &lock)?;
        Ok(Self {
            probe: BufWriter::new(staged.file(PROBE_CSV)?),
            fields: BufWriter::new(staged.file(FIELDS_CSV)?),
            staged,
            _lock: lock,
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        self.staged.target()
    }

    /// Writes the rows `recorder` holds into the set's files and forgets them there.
    pub fn drain(&mut self, recorder: &mut Recorder) -> io::Result<()> {
        recorder.drain_into(&mut self.probe, &mut self.fields)
    }

    /// Adds `summary` as `summary.json`, and the `datapackage.json` of the CSV files, and
    /// commits the set.
    pub fn commit(self, summary: &[u8]) -> io::Result<()> {
        for w in [self.probe, self.fields] {
            w.into_inner().map_err(io::IntoInnerError::into_error)?;
        }
        self.staged.write(SUMMARY_JSON, summary)?;
        self.staged
            .write(DATAPACKAGE_JSON, &schema::run_package()?)?;
        self.staged.commit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Simulation;
    use crate::artifacts::rows::{Bound, columns, read_table};
    use crate::presets;

    /// The header of a table of rows `T`.
    fn header<T: serde::de::DeserializeOwned>() -> String {
        columns::<T>().join(",")
    }

    /// Saves `rec` into `dir` as a set.
    fn save(rec: &mut Recorder, dir: &Path) {
        let lock = Lock::beside(dir).unwrap();
        let staged = Staged::create(dir, &lock).unwrap();
        rec.write_csvs(&staged).unwrap();
        staged.commit().unwrap();
    }

    #[test]
    fn run_files_are_all_or_nothing_and_locked() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run");
        let listing = |d: &Path| {
            let mut v: Vec<String> = std::fs::read_dir(d)
                .unwrap()
                .map(|e| e.unwrap().file_name().into_string().unwrap())
                .collect();
            v.sort();
            v
        };
        let mut rec = Recorder::new(FieldGrid::new(6.0, 1.0));
        rec.record(&Snapshot::default());
        let mut files = RunFiles::create(&out).unwrap();
        // A second run into the same folder is refused while the first holds it.
        let e = RunFiles::create(&out).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::ResourceBusy, "{e}");
        files.drain(&mut rec).unwrap();
        assert_eq!(rec.buffered_bytes(), 0);
        // Dropped without a commit: nothing but the lock beside the folder is left.
        drop(files);
        assert_eq!(listing(dir.path()), [".run.poromix-lock"]);
        let mut files = RunFiles::create(&out).unwrap();
        let mut rec = Recorder::new(FieldGrid::new(6.0, 1.0));
        rec.record(&Snapshot::default());
        files.drain(&mut rec).unwrap();
        rec.record(&Snapshot::default());
        files.drain(&mut rec).unwrap();
        files.commit(b"{}").unwrap();
        assert_eq!(
            listing(&out),
            [
                "datapackage.json",
                "fields.csv",
                "probe.csv",
                "summary.json"
            ]
        );
        assert_eq!(listing(dir.path()), [".run.poromix-lock", "run"]);
        let probe = std::fs::read_to_string(out.join("probe.csv")).unwrap();
        assert_eq!(probe.lines().next(), Some(&*header::<ProbeRow>()));
        assert_eq!(probe.lines().count(), 3);
    }

    #[test]
    fn a_spilling_recorder_keeps_little_in_memory_and_writes_every_row() {
        let snap = Snapshot {
            x: vec![0.0; 2001],
            u: vec![1.0; 2001],
            p: vec![2.0; 2001],
            c: vec![3.0; 2001],
            phi: std::array::from_fn(|_| vec![0.25; 2001]),
            phi_fl: vec![0.5; 2001],
            r: vec![0.0; 2001],
            xi: vec![1; 2001],
            x_material: vec![0.0; 2001],
            anisotropic_days: vec![0.0; 2001],
            ..Snapshot::default()
        };
        let grid = FieldGrid::new(1.0, 1.0);
        let (mut spilling, mut plain) = (Recorder::spilling(grid), Recorder::new(grid));
        for step in 0..40 {
            let s = Snapshot {
                step,
                ..snap.clone()
            };
            spilling.record(&s);
            plain.record(&s);
            assert!(spilling.buffered_bytes() <= SPILL_BYTES + 400_000, "{step}");
        }
        assert!(plain.buffered_bytes() > 4 * SPILL_BYTES);
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        save(&mut spilling, &a);
        save(&mut plain, &b);
        for f in ["probe.csv", "fields.csv"] {
            assert_eq!(
                std::fs::read(a.join(f)).unwrap(),
                std::fs::read(b.join(f)).unwrap(),
                "{f}"
            );
        }
        // Saving twice gives the same files (the spilled rows stay readable).
        save(&mut spilling, &b);
        assert_eq!(
            std::fs::read(a.join("fields.csv")).unwrap(),
            std::fs::read(b.join("fields.csv")).unwrap()
        );
    }

    #[test]
    fn field_grid_is_on_step_indices() {
        // Δt = 0.37 h: fields every 16 steps (5.92 h), every one of them kept.
        let g = FieldGrid::new(6.0, 0.37);
        assert_eq!(g.stride, 16);
        assert_eq!((0..1946).filter(|&k| g.contains(k)).count(), 122);
        assert!((g.spacing_hours(0.37) - 5.92).abs() < 1e-12);
        assert_eq!(FieldGrid::new(6.0000001, 1.0).stride, 6);
        assert_eq!(FieldGrid::new(6.0, 0.7).stride, 9);
        // A spacing below Δt gives every step; one beyond any run gives t = 0 only.
        assert_eq!(FieldGrid::new(0.1, 1.0).stride, 1);
        assert_eq!(FieldGrid::new(1e300, 1.0).stride, u64::MAX);
        assert!(FieldGrid::new(1e300, 1.0).contains(0));
    }

    /// `fields.csv`'s `aniso_share`: 1 − ξ at t = 0, then each node's share of the interval
    /// since the previous field row, the time-weighted mean of the switch in force during
    /// each step (with lagged timing the ξ written at the step's start; the first step is
    /// implicit, so its own).
    #[test]
    fn fields_rows_carry_the_anisotropic_share_of_their_interval() {
        let mut p = presets::builtin("static-ic2-kg1-csat").unwrap().params;
        p.domain.elements = 20;
        p.time.end_days = 20.0;
        let mut sim = Simulation::new(p).unwrap();
        let mut rec = Recorder::new(FieldGrid::new(6.0, 1.0));
        let first = sim.snapshot();
        rec.record(&first);
        // By hand: anisotropic hours per node since the last field row.
        let nodes = first.xi.len();
        let (mut hours, mut expected) = (
            vec![0.0; nodes],
            vec![
                first
                    .xi
                    .iter()
                    .map(|&x| f64::from(1 - x))
                    .collect::<Vec<_>>(),
            ],
        );
        let mut before = first;
        while !sim.is_finished() {
            sim.step().unwrap();
            let now = sim.snapshot();
            let held = if before.step == 0 {
                &now.xi
            } else {
                &before.xi
            };
            for (h, &x) in hours.iter_mut().zip(held) {
                *h += f64::from(1 - x);
            }
            if now.step.is_multiple_of(6) {
                expected.push(hours.iter().map(|h| h / 6.0).collect());
                hours.fill(0.0);
            }
            rec.record(&now);
            before = now;
        }
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("run");
        save(&mut rec, &dir);
        let fields = std::fs::File::open(dir.join("fields.csv")).unwrap();
        let bound = Bound {
            row_bytes: 1000,
            lines: 10_000,
        };
        let shares: Vec<f64> = read_table::<FieldsRow>(fields, bound)
            .unwrap()
            .iter()
            .map(|r| r.aniso_share)
            .collect();
        let flat: Vec<f64> = expected.concat();
        assert_eq!(shares.len(), flat.len());
        for (k, (got, want)) in shares.iter().zip(&flat).enumerate() {
            assert!((got - want).abs() < 1e-12, "row {k}: {got} vs {want}");
        }
        // The sliding probe region gives shares strictly between 0 and 1.
        assert!(shares.iter().any(|&x| x > 0.0 && x < 1.0));
    }

    #[test]
    fn rows_per_step_and_fields_on_the_grid() {
        let mut p = presets::builtin("static-ic1-kg1-csat").unwrap().params;
        p.domain.elements = 10;
        p.time.end_days = 0.5;
        let mut sim = Simulation::new(p).unwrap();
        let mut rec = Recorder::new(FieldGrid::new(6.0, 1.0));
        rec.record(&sim.snapshot());
        while !sim.is_finished() {
            sim.step().unwrap();
            rec.record(&sim.snapshot());
        }
        assert_eq!(rec.probe_rows(), 13);
        assert_eq!(rec.field_times(), 3); // t = 0, 6 h, 12 h
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("run");
        save(&mut rec, &dir);
        let probe = std::fs::read_to_string(dir.join("probe.csv")).unwrap();
        assert_eq!(probe.lines().next(), Some(&*header::<ProbeRow>()));
        assert_eq!(probe.lines().count(), 14);
        let fields = std::fs::read_to_string(dir.join("fields.csv")).unwrap();
        assert_eq!(fields.lines().count(), 1 + 3 * 11);
        // No temporary files left behind: the two tables and their datapackage.json.
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 3);
    }
}
