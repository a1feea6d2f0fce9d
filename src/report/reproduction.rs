//! `poromix reproduce` as a library: the [`Reproduction`] plans the 16 scenarios, runs them
//! and the visco-elastic comparison, and writes the report ([`super::reproduce`],
//! [`super::viscosity`]) as one set.

use super::reproduce::{Field, RunInfo, kymograph_svg, markdown, probe_svg};
use super::viscosity as report_viscosity;
use crate::artifacts::atomic::Staged;
use crate::artifacts::lock::Lock;
use crate::artifacts::names::{
    FIGURES_DIR, REPORT_MD, RUNS_DIR, SUMMARY_JSON, VISCOSITY_PROBE_SVG, VISCOSITY_SWITCHES_SVG,
    safe_name,
};
use crate::model::Params;
use crate::model::overrides::{self, Set, SetError};
use crate::presets::{self, Preset, PresetError};
use crate::study::claims::ClaimResult;
use crate::study::plan::Plan;
use crate::study::runner::{self, RunOptions, RunOutcome, StudyError};
use crate::study::viscosity::{self, ViscosityRun};
use std::path::{Path, PathBuf};

/// Hours between the profiles of the kymographs.
pub(crate) const FRAME_HOURS: f64 = 6.0;

/// Why `reproduce` could not run its scenarios or write its report.
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    /// A scenario preset cannot be read.
    #[error(transparent)]
    Preset(#[from] PresetError),
    /// A `--set` that does not apply to a scenario.
    #[error(transparent)]
    Set(#[from] SetError),
    /// A run could not be carried out.
    #[error(transparent)]
    Run(#[from] StudyError),
    /// The folder or a file of the set could not be written.
    #[error("cannot write to {}: {source}", path.display())]
    Io {
        /// The folder or file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
}

/// `poromix reproduce`: the plan of the 16 scenario presets (every run in memory, with its
/// history) and the report set it writes, DIR: REPORT.md, figures/ and runs/, staged in a
/// fresh sibling folder and swapped in as a whole ([`Staged`]) under the lock beside DIR
/// (`.DIR.poromix-lock` in its parent, since DIR itself is swapped), which the plan holds.
#[derive(Debug)]
pub struct Reproduction {
    plan: Plan<(Preset, Params)>,
    staged: Staged,
    sets: Vec<Set>,
}

impl Reproduction {
    /// Locks `out` and stages its set (an unwritable one refused) before anything computes,
    /// then plans every scenario with `sets` applied, on `threads` workers.
    pub fn open(out: &Path, sets: Vec<Set>, threads: usize) -> Result<Self, ReproduceError> {
        let io = |source| ReproduceError::Io {
            path: out.to_path_buf(),
            source,
        };
        let lock = Lock::beside(out).map_err(io)?;
        let staged =
            Staged::create(out, &lock)
                .map_err(io)?
                .owning(&[REPORT_MD, FIGURES_DIR, RUNS_DIR]);
        let mut jobs = Vec::new();
        for name in presets::scenario_names() {
            let preset = presets::load(name)?;
            let params = overrides::apply(&preset.params, &sets)?;
            jobs.push((preset, params));
        }
        Ok(Self {
            plan: Plan::new(jobs, threads).with_lock(lock),
            staged,
            sets,
        })
    }

    /// The worker threads.
    pub fn threads(&self) -> usize {
        self.plan.threads()
    }

    /// The model every scenario runs with (the same overrides, so the same model choices).
    pub fn model(&self) -> String {
        self.plan
            .runs()
            .first()
            .map_or_else(String::new, |(_, p)| p.model_summary())
    }

    /// Runs every scenario, recording its history; the outcomes in scenario order.
    pub fn scenarios(&self) -> Result<Vec<RunOutcome>, ReproduceError> {
        let opts = RunOptions {
            field_every_hours: FRAME_HOURS,
            files: None,
            history: true,
        };
        let done = self
            .plan
            .map(|(p, params)| runner::execute(&p.name, params.clone(), &opts))
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
        Ok(done)
    }

    /// The visco-elastic comparison ([`viscosity::compare`]) on the same overrides.
    pub fn viscosity(&self) -> Result<Vec<ViscosityRun>, ReproduceError> {
        let preset = presets::load(viscosity::VISCOSITY_PRESET)?;
        let base = overrides::apply(&preset.params, &self.sets)?;
        Ok(viscosity::compare(&base, self.threads())?)
    }

    /// Writes the report, its figures and every run's summary into the set and commits it:
    /// `done` the scenarios' outcomes, `results` the claims, `texts` the `--set`s as typed,
    /// `wall` the seconds so far.
    pub fn write(
        self,
        done: &[RunOutcome],
        results: &[ClaimResult],
        texts: &[String],
        wall: f64,
        visco: &[ViscosityRun],
    ) -> Result<(), ReproduceError> {
        let set = &self.staged;
        let dir = set.target();
        let write = |path: String, bytes: &[u8]| {
            set.write(&path, bytes)
                .map_err(|source| ReproduceError::Io {
                    path: dir.join(&path),
                    source,
                })
        };
        let mut infos = Vec::new();
        for ((preset, _), o) in self.plan.runs().iter().zip(done.iter()) {
            let s = &o.series;
            let name = safe_name(&o.preset);
            write(
                format!("{FIGURES_DIR}/{name}-probe.svg"),
                probe_svg(s).as_bytes(),
            )?;
            for (field, tag) in [
                (Field::Xi, "xi"),
                (Field::Pressure, "p"),
                (Field::Oxygen, "c"),
            ] {
                let svg = kymograph_svg(&o.preset, &s.frames, field, s.end_days);
                write(format!("{FIGURES_DIR}/{name}-{tag}.svg"), svg.as_bytes())?;
            }
            let summary =
                o.summary(&o.preset, texts)
                    .to_json()
                    .map_err(|e| ReproduceError::Io {
                        path: dir.join(RUNS_DIR),
                        source: std::io::Error::other(e),
                    })?;
            write(
                format!("{RUNS_DIR}/{name}/{SUMMARY_JSON}"),
                summary.as_bytes(),
            )?;
            infos.push(RunInfo {
                name: o.preset.clone(),
                description: preset.description.clone(),
                figures: preset.figures.clone(),
                steps: o.steps,
                wall_s: o.wall_s,
                warnings: o.warnings(),
            });
        }
        let mut command = String::from("poromix reproduce");
        for s in texts {
            command.push_str(&format!(" --set {s}"));
        }
        let pairs: Vec<_> = done.iter().map(|o| &o.series).zip(infos.iter()).collect();
        let mut md = markdown(results, &pairs, &command, &self.model(), wall);
        md.push('\n');
        md.push_str(&report_viscosity::markdown(visco, &command));
        write(
            format!("{FIGURES_DIR}/{VISCOSITY_SWITCHES_SVG}"),
            report_viscosity::switches_svg(visco).as_bytes(),
        )?;
        write(
            format!("{FIGURES_DIR}/{VISCOSITY_PROBE_SVG}"),
            report_viscosity::probe_svg(visco).as_bytes(),
        )?;
        write(REPORT_MD.to_string(), md.as_bytes())?;
        let target = dir.to_path_buf();
        self.staged.commit().map_err(|source| ReproduceError::Io {
            path: target,
            source,
        })
    }
}
