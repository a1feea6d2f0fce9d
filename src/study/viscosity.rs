//! What the visco-elastic stress does to the anisotropy/isotropy waves (the paper's
//! "Future perspectives": a viscous term "with the purpose of damping out the
//! propagation of the anisotropy/isotropy waves"): [`VISCOSITY_PRESET`] run at every
//! [`VISCOSITIES`] η, and for each the switching episodes at the probe (crossings of ½ by
//! its daily anisotropic share, MODEL.md §6.5) and its share over the run, the peaks of
//! φ_n there and its final value; [`crate::report::viscosity`] writes them as a table and two
//! figures. `poromix reproduce` puts them into its report.

use crate::model::Params;
use crate::model::laws;
use crate::study::outcomes::OutcomeObserver;
use crate::study::plan::Plan;
use crate::study::runner::{self, RunOptions, RunOutcome, StudyError};

/// The scenario whose probe switches most often (the example).
pub const VISCOSITY_PRESET: &str = "static-ic2-kg1-csat";

/// The viscosities η compared, dyne·s/cm² (0 is the paper's elastic solid).
pub const VISCOSITIES: [f64; 9] = [0.0, 1e6, 1e7, 1e8, 2e8, 3e8, 4e8, 1e9, 1e10];

/// One η's run and what it did.
#[derive(Debug)]
pub struct ViscosityRun {
    /// η, dyne·s/cm².
    pub eta: f64,
    /// The run (its series holds the probe history).
    pub run: RunOutcome,
    /// Its outcomes.
    pub outcomes: OutcomeObserver,
    /// The outcomes of the same run with half the time step (are the switches resolved?).
    pub half_step: OutcomeObserver,
}

impl ViscosityRun {
    /// The Kelvin–Voigt relaxation time of the probe's solid at t = 0,
    /// η / (H_A φ_s), days: how long the strain lags the stress.
    pub(crate) fn relaxation_days(&self) -> f64 {
        let p = &self.run.params;
        let phi0 = laws::initial_fractions(p, 0.5 * p.domain.length_cm);
        let stiffness = laws::oedometric_modulus(&p.mechanics) * laws::solid_fraction(&phi0);
        self.eta / stiffness / 86_400.0
    }
}

/// Runs `base` (the preset's parameters, the user's overrides applied) at every η of
/// [`VISCOSITIES`] on `threads` threads.
pub fn compare(base: &Params, threads: usize) -> Result<Vec<ViscosityRun>, StudyError> {
    let one = |&eta: &f64| {
        let mut params = base.clone();
        params.mechanics.viscosity = eta;
        let mut half = params.clone();
        half.time.dt_hours /= 2.0;
        let (half_step, _) = crate::study::outcomes::run(half);
        let mut outcomes = OutcomeObserver::new(params.time.end_days);
        let opts = RunOptions {
            field_every_hours: 24.0,
            files: None,
            history: true,
        };
        let run = runner::execute_with(VISCOSITY_PRESET, params, &opts, &mut [&mut outcomes])?;
        Ok(ViscosityRun {
            eta,
            run,
            outcomes,
            half_step,
        })
    };
    Plan::new(VISCOSITIES.to_vec(), threads)
        .map(one)
        .into_iter()
        .collect()
}
