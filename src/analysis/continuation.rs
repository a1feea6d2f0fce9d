//! Pseudo-arclength continuation of the steady states over one parameter: the branches,
//! their stability along the way and the events that mark them (see [the module](super)).

use super::states::{
    Regime, Stability, WellMixed, ZERO_EIGENVALUE_TOL, admissible, classify, eigenvalues,
    newton_starts, newton_with, steady_states,
};
use crate::model::Params;
use crate::model::laws::{self, N};
use crate::model::schema;
use crate::plot::format::short;
use nalgebra::{Complex, Matrix4, SMatrix, SVector, Vector4};

/// The unknowns of the continuation: (φ_n, φ_v, φ_q, φ_ECM, s), s the scaled parameter.
type Vector5 = SVector<f64, 5>;
/// How the continuation parameter is spaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// s = (k − lo)/(hi − lo).
    Linear,
    /// s = log(k/lo)/log(hi/lo): the arclength sees decades (lo > 0).
    Log,
}

/// What `--continue KEY=LO:HI[:log]` asks for: one number key of the schema over [lo, hi].
#[derive(Debug, Clone, PartialEq)]
pub struct Continuation {
    /// The dotted key, e.g. `cells.k_g`.
    pub key: String,
    /// The range's lower end.
    pub lo: f64,
    /// The range's upper end (> lo).
    pub hi: f64,
    /// Linear or logarithmic spacing.
    pub scale: Scale,
}

impl Continuation {
    /// The parameter value at the scaled coordinate s (s ∈ [0, 1] spans [lo, hi]).
    pub fn value(&self, s: f64) -> f64 {
        match self.scale {
            Scale::Linear => self.lo + s * (self.hi - self.lo),
            Scale::Log => self.lo * (self.hi / self.lo).powf(s),
        }
    }

    /// The scaled coordinate of the parameter value `v`.
    pub(crate) fn coordinate(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => (v - self.lo) / (self.hi - self.lo),
            Scale::Log => (v / self.lo).ln() / (self.hi / self.lo).ln(),
        }
    }

    /// `base` with the key set to the value at s (not validated: the corrector may look
    /// just outside [lo, hi]).
    pub fn params(&self, base: &Params, s: f64) -> Params {
        let mut p = base.clone();
        if let Some(doc) = schema::doc(&self.key) {
            doc.write_real_unchecked(&mut p, self.value(s));
        }
        p
    }

    /// The well-mixed system at s.
    pub fn system(&self, base: &Params, s: f64) -> WellMixed {
        WellMixed::new(&self.params(base, s))
    }

    /// Whether the range can be traced: the well-mixed model must be finite
    /// ([`finite_at`]) at both ends, and the scaled coordinate must span finite numbers
    /// (HI − LO, or HI/LO on a log scale, finite). The error names the key, the end that
    /// fails and, when the value in `base` is usable, about how far the key can go.
    pub fn check(&self, base: &Params) -> Result<(), RangeNotTraceable> {
        let key = &self.key;
        let own = schema::doc(key)
            .and_then(|d| d.get(base))
            .filter(|&v| finite_at(base, key, v));
        for (end, towards) in [(self.lo, "down to"), (self.hi, "up to")] {
            if !finite_at(base, key, end) {
                return Err(RangeNotTraceable::Overflows {
                    key: key.clone(),
                    end,
                    usable: own.map(|v| (v, towards, usable_end(base, key, v, end))),
                });
            }
        }
        let span = match self.scale {
            Scale::Linear => self.hi - self.lo,
            Scale::Log => self.hi / self.lo,
        };
        if !span.is_finite() {
            return Err(RangeNotTraceable::SpanOverflows {
                key: key.clone(),
                scale: self.scale,
                lo: self.lo,
                hi: self.hi,
            });
        }
        Ok(())
    }
}

/// Why a range cannot be traced ([`Continuation::check`]).
#[derive(Debug, Clone, PartialEq)]
pub enum RangeNotTraceable {
    /// The well-mixed model is not finite at an end.
    Overflows {
        /// The key.
        key: String,
        /// The end.
        end: f64,
        /// The key's value in the base, which way the end lies ("down to", "up to") and
        /// about how far the key can go from it, when the base's value is usable.
        usable: Option<(f64, &'static str, f64)>,
    },
    /// HI − LO (HI/LO on a log scale) is not a finite number.
    SpanOverflows {
        /// The key.
        key: String,
        /// The spacing.
        scale: Scale,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
}

impl std::fmt::Display for RangeNotTraceable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RangeNotTraceable::Overflows { key, end, usable } => {
                write!(
                    f,
                    "at {key} = {end:e} the well-mixed model overflows (its rates or \
                     eigenvalues are not finite)"
                )?;
                if let Some((v, towards, to)) = usable {
                    write!(
                        f,
                        "; from its value here ({}) it is usable {towards} about {}",
                        short(*v),
                        short(*to)
                    )?;
                }
                Ok(())
            }
            RangeNotTraceable::SpanOverflows { key, scale, lo, hi } => {
                let what = match scale {
                    Scale::Linear => "HI − LO",
                    Scale::Log => "HI/LO",
                };
                write!(
                    f,
                    "{what} overflows for {key} over [{lo:e}, {hi:e}]: a range needs {what} below {:e}",
                    f64::MAX
                )
            }
        }
    }
}

impl std::error::Error for RangeNotTraceable {}

/// Whether the well-mixed model of `base` with `key` = `v` is finite: its rate scale and,
/// in every regime, the trivial state's eigenvalues and the right side and Jacobian at
/// every Newton start ([`newton_starts`]).
pub fn finite_at(base: &Params, key: &str, v: f64) -> bool {
    let Some(doc) = schema::doc(key) else {
        return false;
    };
    let mut p = base.clone();
    if !doc.write_real_unchecked(&mut p, v) {
        return false;
    }
    let sys = WellMixed::new(&p);
    let starts = newton_starts();
    v.is_finite()
        && sys.rate_scale().is_finite()
        && Regime::ALL.iter().all(|&r| {
            sys.trivial_eigenvalues(r)
                .iter()
                .all(|z| z.re.is_finite() && z.im.is_finite())
                && starts.iter().all(|phi| {
                    sys.rhs(phi, r).iter().all(|x| x.is_finite())
                        && sys.jacobian(phi, r).iter().all(|x| x.is_finite())
                })
        })
}

/// The last value from `good` towards `bad` at which the model is still finite
/// ([`finite_at`]), by bisection (on log |v| when both have the same sign).
fn usable_end(base: &Params, key: &str, good: f64, bad: f64) -> f64 {
    let log = good * bad > 0.0;
    let (mut a, mut b) = if log {
        (good.abs().ln(), bad.abs().ln())
    } else {
        (good, bad)
    };
    let value = |x: f64| if log { good.signum() * x.exp() } else { x };
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if finite_at(base, key, value(m)) {
            a = m;
        } else {
            b = m;
        }
    }
    value(a)
}

/// Why a point of a branch is marked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Event {
    /// A fold (turning point): the parameter component of the tangent changes sign.
    Fold,
    /// A complex pair of eigenvalues crosses the imaginary axis.
    Hopf,
    /// A real eigenvalue crosses zero away from a fold: a branch point (transcritical or
    /// pitchfork), where another branch crosses this one.
    Branch,
    /// r crosses r̄: the state enters or leaves the regime it implies (H_r).
    SwitchAnisotropy,
    /// c_ext crosses c_thr (H_c); only when the parameter moves one of them.
    SwitchOxygen,
    /// The branch leaves the admissible set here: it meets the trivial state φ = 0.
    BoundaryTrivial,
    /// The branch leaves the admissible set here: the fraction with this index reaches 0.
    BoundaryFraction(usize),
    /// The branch leaves the admissible set here: φ_fl reaches 0.
    BoundaryFluid,
    /// The continuation could not go on (the step fell below its minimum, or the step
    /// budget ran out).
    Stuck,
}

impl Event {
    /// The CSV word: `fold`, `hopf`, `branch`, `switch(H_r)`, `switch(H_c)`,
    /// `boundary(trivial)`, `boundary(phi_v=0)`, `boundary(phi_fl=0)`, `stuck`.
    pub(crate) fn tag(&self) -> String {
        match self {
            Event::Fold => "fold".into(),
            Event::Hopf => "hopf".into(),
            Event::Branch => "branch".into(),
            Event::SwitchAnisotropy => "switch(H_r)".into(),
            Event::SwitchOxygen => "switch(H_c)".into(),
            Event::BoundaryTrivial => "boundary(trivial)".into(),
            Event::BoundaryFraction(i) => format!("boundary({}=0)", laws::SPECIES[*i]),
            Event::BoundaryFluid => "boundary(phi_fl=0)".into(),
            Event::Stuck => "stuck".into(),
        }
    }

    /// Whether the event changes the stability (folds, Hopf and branch points).
    pub fn is_bifurcation(&self) -> bool {
        matches!(self, Event::Fold | Event::Hopf | Event::Branch)
    }
}

/// One point of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPoint {
    /// The parameter's value.
    pub value: f64,
    /// Its scaled coordinate s.
    pub s: f64,
    /// (φ_n, φ_v, φ_q, φ_ECM).
    pub phi: Vector4<f64>,
    /// The eigenvalue of largest real part, 1/s.
    pub leading: Complex<f64>,
    /// Stability within the branch's regime.
    pub stability: Stability,
    /// Whether the state implies the branch's regime.
    pub self_consistent: bool,
    /// r − r̄.
    pub r_margin: f64,
    /// The event marked here, if any.
    pub event: Option<Event>,
}

/// A branch of steady states of one regime, in order of arclength.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// 1, 2, … in the order of [`continue_branches`]'s result.
    pub id: usize,
    /// The regime whose ODEs its states solve.
    pub regime: Regime,
    /// Whether it is the trivial branch φ = 0.
    pub trivial: bool,
    /// The points.
    pub points: Vec<BranchPoint>,
}

impl Branch {
    /// The marked points.
    pub fn events(&self) -> impl Iterator<Item = (&BranchPoint, Event)> {
        self.points.iter().filter_map(|p| p.event.map(|e| (p, e)))
    }

    /// Whether any point is self-consistent.
    pub(crate) fn ever_self_consistent(&self) -> bool {
        self.points.iter().any(|p| p.self_consistent)
    }
}

/// Continuation settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracing {
    /// Parameter values at which steady states are seeded (spread evenly in s).
    pub seeds: usize,
    /// Largest arclength step (in the scaled (φ, s) space).
    pub max_step: f64,
    /// Smallest arclength step before the branch is given up ([`Event::Stuck`]).
    pub min_step: f64,
    /// Most steps in each direction from a seed.
    pub max_steps: usize,
    /// Points of the trivial branch φ = 0 (evenly spread in s, events added).
    pub trivial_samples: usize,
}

impl Default for Tracing {
    fn default() -> Self {
        Self {
            seeds: 9,
            max_step: 0.01,
            min_step: 1e-9,
            max_steps: 5_000,
            trivial_samples: 100,
        }
    }
}

/// A one-parameter family of right sides, as the continuation sees it (s the scaled
/// parameter).
trait Family {
    /// f(φ; s), 1/s.
    fn rhs(&self, phi: &Vector4<f64>, s: f64) -> Vector4<f64>;
    /// ∂f/∂φ at (φ; s), 1/s.
    fn jacobian(&self, phi: &Vector4<f64>, s: f64) -> Matrix4<f64>;
    /// The scale of zero eigenvalues at s, 1/s.
    fn rate_scale(&self, s: f64) -> f64;
    /// [r − r̄, c_ext − c_thr] at (φ; s).
    fn margins(&self, phi: &Vector4<f64>, s: f64) -> [f64; 2];
    /// Whether φ implies the family's regime at s.
    fn self_consistent(&self, phi: &Vector4<f64>, s: f64) -> bool;
    /// The parameter value at s.
    fn value(&self, s: f64) -> f64;
}

/// The well-mixed ODEs of one regime along a [`Continuation`].
struct RegimeFamily<'a> {
    base: &'a Params,
    spec: &'a Continuation,
    regime: Regime,
}

impl Family for RegimeFamily<'_> {
    fn rhs(&self, phi: &Vector4<f64>, s: f64) -> Vector4<f64> {
        self.spec.system(self.base, s).rhs(phi, self.regime)
    }
    fn jacobian(&self, phi: &Vector4<f64>, s: f64) -> Matrix4<f64> {
        self.spec.system(self.base, s).jacobian(phi, self.regime)
    }
    fn rate_scale(&self, s: f64) -> f64 {
        self.spec.system(self.base, s).rate_scale()
    }
    fn margins(&self, phi: &Vector4<f64>, s: f64) -> [f64; 2] {
        let sys = self.spec.system(self.base, s);
        [sys.isotropy(phi) - sys.r_bar, sys.c_ext - sys.c_thr]
    }
    fn self_consistent(&self, phi: &Vector4<f64>, s: f64) -> bool {
        self.spec.system(self.base, s).implied_regime(phi) == self.regime
    }
    fn value(&self, s: f64) -> f64 {
        self.spec.value(s)
    }
}

/// Pseudo-arclength continuation of the branches of one family.
struct Tracer<F> {
    family: F,
    /// Residual scale: f is divided by it so that the scaled system is O(φ).
    scale: f64,
    /// Whether the branch traced is the trivial one (else reaching φ = 0 ends it).
    trivial: bool,
}

/// A corrected point and the tangent there.
#[derive(Debug, Clone, Copy)]
struct Node {
    y: Vector5,
    t: Vector5,
}

fn phi_of(y: &Vector5) -> Vector4<f64> {
    Vector4::new(y[0], y[1], y[2], y[3])
}

impl<F: Family> Tracer<F> {
    fn residual(&self, y: &Vector5) -> Vector4<f64> {
        self.family.rhs(&phi_of(y), y[4]) / self.scale
    }

    /// [∂F/∂φ | ∂F/∂s] of the scaled residual; ∂F/∂s by a central difference.
    fn jacobian(&self, y: &Vector5) -> SMatrix<f64, 4, 5> {
        let j = self.family.jacobian(&phi_of(y), y[4]) / self.scale;
        let ds = 1e-6;
        let mut up = *y;
        let mut down = *y;
        up[4] += ds;
        down[4] -= ds;
        let fs = (self.residual(&up) - self.residual(&down)) / (2.0 * ds);
        let mut a = SMatrix::<f64, 4, 5>::zeros();
        a.fixed_view_mut::<4, 4>(0, 0).copy_from(&j);
        a.fixed_view_mut::<4, 1>(0, 4).copy_from(&fs);
        a
    }

    /// The unit tangent at y (the null vector of the Jacobian), oriented along `reference`.
    fn tangent(&self, y: &Vector5, reference: &Vector5) -> Option<Vector5> {
        let a = self.jacobian(y);
        let mut m = SMatrix::<f64, 5, 5>::zeros();
        m.fixed_view_mut::<4, 5>(0, 0).copy_from(&a);
        m.set_row(4, &reference.transpose());
        let mut rhs = Vector5::zeros();
        rhs[4] = 1.0;
        let t = match m.lu().solve(&rhs) {
            Some(t) if t.iter().all(|v| v.is_finite()) && t.norm() > 0.0 => t,
            _ => {
                // The null vector of the 4 × 5 Jacobian: the right singular vector of the
                // smallest singular value of the square matrix with a zero row added.
                let mut sq = SMatrix::<f64, 5, 5>::zeros();
                sq.fixed_view_mut::<4, 5>(0, 0).copy_from(&a);
                let svd = sq.svd(false, true);
                let vt = svd.v_t?;
                let k = svd.singular_values.imin();
                vt.row(k).transpose()
            }
        };
        let t = t.normalize();
        Some(if t.dot(reference) < 0.0 { -t } else { t })
    }

    /// Newton's method on [F(y); t·(y − y_pred)] = 0; the point and its iteration count.
    fn correct(&self, y_pred: &Vector5, t: &Vector5) -> Option<(Vector5, usize)> {
        let mut y = *y_pred;
        for it in 1..=12 {
            let f = self.residual(&y);
            let mut m = SMatrix::<f64, 5, 5>::zeros();
            m.fixed_view_mut::<4, 5>(0, 0).copy_from(&self.jacobian(&y));
            m.set_row(4, &t.transpose());
            let mut g = Vector5::zeros();
            g.fixed_view_mut::<4, 1>(0, 0).copy_from(&f);
            g[4] = t.dot(&(y - y_pred));
            let dy = m.lu().solve(&(-g))?;
            if !dy.iter().all(|v| v.is_finite()) {
                return None;
            }
            y += dy;
            if dy.amax() <= 1e-12 * (1.0 + y.amax()) {
                let f = self.residual(&y);
                return (f.amax() <= 1e-10 * phi_of(&y).amax().max(1e-9)).then_some((y, it));
            }
        }
        None
    }

    /// Newton's method on F(φ, s) = 0 at fixed s.
    fn fixed(&self, phi: Vector4<f64>, s: f64) -> Option<Vector4<f64>> {
        newton_with(
            |p| self.family.rhs(p, s),
            |p| self.family.jacobian(p, s),
            self.family.rate_scale(s),
            phi,
        )
    }

    /// Whether y may be on the branch: admissible, s in [0, 1], and (for a branch that is
    /// not the trivial one) not the trivial state.
    fn acceptable(&self, y: &Vector5) -> bool {
        let phi = phi_of(y);
        let s_ok = (-1e-12..=1.0 + 1e-12).contains(&y[4]);
        s_ok && admissible(&phi) && (self.trivial || phi.amax() > 1e-13)
    }

    /// The eigenvalues at y, largest real part first.
    fn spectrum(&self, y: &Vector5) -> Option<[Complex<f64>; 4]> {
        eigenvalues(&self.family.jacobian(&phi_of(y), y[4]))
    }

    /// The eigenvalue of largest real part at y.
    fn leading(&self, y: &Vector5) -> Complex<f64> {
        self.spectrum(y)
            .map_or(Complex::new(f64::NAN, f64::NAN), |l| l[0])
    }

    fn point(&self, y: &Vector5, event: Option<Event>) -> BranchPoint {
        let phi = phi_of(y).map(|v| v.max(0.0));
        let s = y[4];
        let l = eigenvalues(&self.family.jacobian(&phi, s));
        BranchPoint {
            value: self.family.value(s),
            s,
            phi,
            leading: l.map_or(Complex::new(f64::NAN, f64::NAN), |l| l[0]),
            stability: classify(l.as_ref(), self.family.rate_scale(s)),
            self_consistent: self.family.self_consistent(&phi, s),
            r_margin: self.family.margins(&phi, s)[0],
            event,
        }
    }

    /// The test functions whose sign changes mark events: [t_s, max Re λ − tol, r − r̄,
    /// c_ext − c_thr], tol = [`ZERO_EIGENVALUE_TOL`] · rate scale, so that a zero eigenvalue
    /// held along the branch (a continuum of states) is not taken for a crossing.
    fn tests(&self, n: &Node) -> [f64; 4] {
        let s = n.y[4];
        let [r, c] = self.family.margins(&phi_of(&n.y), s);
        let tol = ZERO_EIGENVALUE_TOL * self.family.rate_scale(s);
        [n.t[4], self.leading(&n.y).re - tol, r, c]
    }

    /// The corrected point at arclength h from `from` along its tangent.
    fn at(&self, from: &Node, h: f64) -> Option<Node> {
        let (y, _) = self.correct(&(from.y + from.t * h), &from.t)?;
        let t = self.tangent(&y, &from.t)?;
        Some(Node { y, t })
    }

    /// Bisection on the arclength in (0, h) for the sign change of test function `i` of
    /// [`Tracer::tests`] (its sign at `from` differs from its sign at h).
    fn locate(&self, from: &Node, h: f64, i: usize) -> Option<Node> {
        let sign0 = self.tests(from)[i] > 0.0;
        let (mut lo, mut hi) = (0.0, h);
        let mut best = None;
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            let n = self.at(from, mid)?;
            if (self.tests(&n)[i] > 0.0) == sign0 {
                lo = mid;
            } else {
                hi = mid;
                best = Some(n);
            }
            if hi - lo <= 1e-12 * h {
                break;
            }
        }
        best.or_else(|| self.at(from, hi))
    }

    /// The last acceptable point in (0, h) by bisection, where the point at h is not.
    fn last_acceptable(&self, from: &Node, h: f64) -> Node {
        let (mut lo, mut hi) = (0.0, h);
        let mut best = *from;
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            match self.at(from, mid) {
                Some(n) if self.acceptable(&n.y) => {
                    lo = mid;
                    best = n;
                }
                _ => hi = mid,
            }
            if hi - lo <= 1e-13 * h {
                break;
            }
        }
        best
    }

    /// The events between `from` and `to` (at arclength h from it), located and ordered
    /// along the branch.
    fn events_between(&self, from: &Node, to: &Node, h: f64) -> Vec<BranchPoint> {
        let (a, b) = (self.tests(from), self.tests(to));
        let changed = |i: usize| a[i] != 0.0 && b[i] != 0.0 && (a[i] > 0.0) != (b[i] > 0.0);
        let mut out: Vec<(f64, BranchPoint)> = Vec::new();
        let mut mark = |i: usize, event: &dyn Fn(&Node) -> Event| {
            if let Some(n) = self.locate(from, h, i) {
                let along = (n.y - from.y).dot(&from.t);
                out.push((along, self.point(&n.y, Some(event(&n)))));
            }
        };
        let fold = changed(0);
        if fold {
            mark(0, &|_| Event::Fold);
        }
        // A fold's stability change is the fold's own.
        if changed(1) && !fold {
            mark(1, &|n| {
                let complex = self.leading(&n.y).im.abs() > 1e-6 * self.family.rate_scale(n.y[4]);
                if complex { Event::Hopf } else { Event::Branch }
            });
        }
        if changed(2) {
            mark(2, &|_| Event::SwitchAnisotropy);
        }
        if changed(3) {
            mark(3, &|_| Event::SwitchOxygen);
        }
        out.sort_by(|x, y| x.0.total_cmp(&y.0));
        out.into_iter().map(|(_, p)| p).collect()
    }

    /// Why the branch ends at y (not acceptable just beyond it), when not at the range's end.
    fn boundary_event(&self, y: &Vector5) -> Option<Event> {
        let phi = phi_of(y);
        if phi.amax() < 1e-6 {
            return Some(Event::BoundaryTrivial);
        }
        if 1.0 - phi.sum() < 1e-6 {
            return Some(Event::BoundaryFluid);
        }
        phi.iter()
            .position(|&v| v < 1e-7)
            .map(Event::BoundaryFraction)
    }

    /// Traces from `seed` in the direction of s growing (`forward`) or shrinking; the
    /// points after the seed.
    fn trace(&self, seed: Vector5, forward: bool, tr: &Tracing) -> Vec<BranchPoint> {
        let mut out = Vec::new();
        let mut dir = Vector5::zeros();
        dir[4] = if forward { 1.0 } else { -1.0 };
        let Some(t0) = self.tangent(&seed, &dir) else {
            return out;
        };
        let mut node = Node { y: seed, t: t0 };
        let mut h = tr.max_step * 0.1;
        for _ in 0..tr.max_steps {
            if h < tr.min_step {
                out.push(self.point(&node.y, Some(Event::Stuck)));
                return out;
            }
            let pred = node.y + node.t * h;
            let Some((y, iters)) = self.correct(&pred, &node.t) else {
                h *= 0.5;
                continue;
            };
            let Some(t) = self.tangent(&y, &node.t) else {
                h *= 0.5;
                continue;
            };
            // Step control: the corrector must stay near the predictor and the tangent must
            // turn by less than ~10° (this also keeps the corrector on its own branch where
            // two cross).
            if (y - pred).norm() > 0.2 * h || t.dot(&node.t) < 0.985 {
                h *= 0.5;
                continue;
            }
            let next = Node { y, t };
            if !self.acceptable(&y) {
                let mut end = self.last_acceptable(&node, h);
                let hh = (end.y - node.y).dot(&node.t).max(0.0);
                let bound = if end.y[4] > 0.5 { 1.0 } else { 0.0 };
                let at_range_end = (end.y[4] - bound).abs() < 1e-6;
                if at_range_end && let Some(phi) = self.fixed(phi_of(&end.y), bound) {
                    // The end of the range: land exactly on it.
                    end.y = Vector5::new(phi[0], phi[1], phi[2], phi[3], bound);
                }
                let event = self.boundary_event(&end.y);
                if !at_range_end && event.is_none() {
                    // Not at the boundary yet: near a branch point the corrector can jump to
                    // the other branch before this one leaves the admissible set. Go on from
                    // the last good point with a smaller step.
                    if hh > 0.0 {
                        out.extend(self.events_between(&node, &end, hh));
                        out.push(self.point(&end.y, None));
                        node = end;
                        h = 0.5 * hh;
                    } else {
                        h *= 0.5;
                    }
                    continue;
                }
                out.extend(self.events_between(&node, &end, hh));
                out.push(self.point(&end.y, if at_range_end { None } else { event }));
                return out;
            }
            out.extend(self.events_between(&node, &next, h));
            out.push(self.point(&y, None));
            node = next;
            if iters <= 3 {
                h = (h * 1.5).min(tr.max_step);
            }
        }
        out.push(self.point(&node.y, Some(Event::Stuck)));
        out
    }

    /// The whole branch through `seed`: both directions joined (a direction that starts at
    /// the range's end is empty).
    fn branch(&self, seed: Vector5, tr: &Tracing) -> Vec<BranchPoint> {
        let back = if seed[4] > 0.0 {
            self.trace(seed, false, tr)
        } else {
            Vec::new()
        };
        let fwd = if seed[4] < 1.0 {
            self.trace(seed, true, tr)
        } else {
            Vec::new()
        };
        let mut points: Vec<BranchPoint> = back.into_iter().rev().collect();
        points.push(self.point(&seed, None));
        points.extend(fwd);
        points
    }

    /// The trivial branch φ = 0, known in closed form: `samples` + 1 points evenly spread
    /// in s, with its events (the largest real eigenvalue, r − r̄ and c_ext − c_thr changing
    /// sign) located by bisection in s. Needs no tangent, so it is traced even where the
    /// trivial state is not isolated (k_deg = 0 makes every (0, 0, 0, φ_ECM) steady).
    fn trivial_branch(&self, samples: usize) -> Vec<BranchPoint> {
        let zero = Vector4::zeros();
        let tests = |s: f64| {
            let [r, c] = self.family.margins(&zero, s);
            let lead = eigenvalues(&self.family.jacobian(&zero, s))
                .map_or(Complex::new(f64::NAN, f64::NAN), |l| l[0]);
            let tol = ZERO_EIGENVALUE_TOL * self.family.rate_scale(s);
            ([lead.re - tol, r, c], lead)
        };
        let at =
            |s: f64, event: Option<Event>| self.point(&Vector5::new(0.0, 0.0, 0.0, 0.0, s), event);
        let n = samples.max(1);
        let mut out = vec![at(0.0, None)];
        for k in 1..=n {
            let (s0, s1) = ((k - 1) as f64 / n as f64, k as f64 / n as f64);
            let (a, b) = (tests(s0).0, tests(s1).0);
            let mut found: Vec<(f64, Event)> = Vec::new();
            for i in 0..3 {
                if a[i] == 0.0 || b[i] == 0.0 || (a[i] > 0.0) == (b[i] > 0.0) {
                    continue;
                }
                let (mut lo, mut hi) = (s0, s1);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if (tests(mid).0[i] > 0.0) == (a[i] > 0.0) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let event = match i {
                    0 if tests(hi).1.im.abs() > 1e-6 * self.family.rate_scale(hi) => Event::Hopf,
                    0 => Event::Branch,
                    1 => Event::SwitchAnisotropy,
                    _ => Event::SwitchOxygen,
                };
                found.push((hi, event));
            }
            found.sort_by(|x, y| x.0.total_cmp(&y.0));
            out.extend(found.into_iter().map(|(s, e)| at(s, Some(e))));
            out.push(at(s1, None));
        }
        out
    }

    /// Whether the state φ at s lies on `branch` (its interpolated state at s, or a Newton
    /// solve from there, is φ).
    fn covers(&self, branch: &[BranchPoint], phi: &Vector4<f64>, s: f64) -> bool {
        let same = |a: &Vector4<f64>| (a - phi).amax() <= 1e-7 * phi.amax().max(a.amax()) + 1e-14;
        branch.iter().any(|p| p.s == s && same(&p.phi))
            || branch.windows(2).any(|w| {
                let (lo, hi) = if w[0].s <= w[1].s {
                    (&w[0], &w[1])
                } else {
                    (&w[1], &w[0])
                };
                if !(lo.s <= s && s <= hi.s) || hi.s == lo.s {
                    return false;
                }
                let guess = lo.phi + (hi.phi - lo.phi) * ((s - lo.s) / (hi.s - lo.s));
                same(&guess) || self.fixed(guess, s).is_some_and(|p| same(&p))
            })
    }
}

/// Every branch of steady states of every regime over the parameter range of `spec`:
/// steady states are seeded at `tracing.seeds` parameter values, and each seed not on a
/// branch already traced is followed in both directions until the range ends or the
/// branch leaves the admissible set. The trivial branch φ = 0 is known and sampled
/// instead; states with a zero eigenvalue
/// ([`SteadyState::degenerate`](super::states::SteadyState::degenerate)) are not continued.
/// Branches are ordered by regime ([`Regime::ALL`]), the trivial one first.
pub fn continue_branches(base: &Params, spec: &Continuation, tracing: &Tracing) -> Vec<Branch> {
    let scale = WellMixed::new(base).rate_scale();
    let mut branches: Vec<Branch> = Vec::new();
    for regime in Regime::ALL {
        let trivial = Tracer {
            family: RegimeFamily { base, spec, regime },
            scale,
            trivial: true,
        };
        let mut mine: Vec<Branch> = vec![Branch {
            id: 0,
            regime,
            trivial: true,
            points: trivial.trivial_branch(tracing.trivial_samples),
        }];
        let seeds = tracing.seeds.max(2);
        for k in 0..seeds {
            let s = k as f64 / (seeds - 1) as f64;
            let sys = spec.system(base, s);
            for state in steady_states(&sys, regime).states {
                // The trivial branch is known; a continuum of states has no unique
                // tangent and is not continued.
                if state.is_trivial() || state.degenerate {
                    continue;
                }
                let tracer = Tracer {
                    family: RegimeFamily { base, spec, regime },
                    scale,
                    trivial: false,
                };
                if mine
                    .iter()
                    .filter(|b| !b.trivial)
                    .any(|b| tracer.covers(&b.points, &state.phi, s))
                {
                    continue;
                }
                let p = state.phi;
                let points = tracer.branch(Vector5::new(p[0], p[1], p[2], p[3], s), tracing);
                mine.push(Branch {
                    id: 0,
                    regime,
                    trivial: false,
                    points,
                });
            }
        }
        mine.sort_by(|a, b| {
            b.trivial.cmp(&a.trivial).then(
                a.points[0].phi[N]
                    .total_cmp(&b.points[0].phi[N])
                    .then(a.points[0].s.total_cmp(&b.points[0].s)),
            )
        });
        branches.extend(mine);
    }
    for (i, b) in branches.iter_mut().enumerate() {
        b.id = i + 1;
    }
    branches
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::laws::{ECM, Q, V};
    use crate::report::steady::{bifurcation_svg, branches_csv};

    fn default_system() -> WellMixed {
        WellMixed::new(&Params::default())
    }

    #[test]
    fn continuation_finds_the_transcritical_points_in_k_g() {
        let p = Params::default();
        let spec = Continuation {
            key: "cells.k_g".into(),
            lo: 1e-8,
            hi: 1e-4,
            scale: Scale::Log,
        };
        let branches = continue_branches(&p, &spec, &Tracing::default());
        let sys = default_system();
        let k = &sys.cells;
        let m = sys.c_ext / (k.k_sat + sys.c_ext);
        let c0 = laws::consumption_diagonal(k, false, true);
        let c1 = laws::consumption_diagonal(k, true, true);
        let k_iso = c0[N] / m;
        let k_aniso = (c1[N] - k.beta / (k.tau_m * c1[Q])) / m;
        let near = |v: f64, w: f64| (v / w - 1.0).abs() < 1e-6;
        for (regime, k_star) in [(Regime::ALL[0], k_iso), (Regime::ALL[1], k_aniso)] {
            let mine: Vec<&Branch> = branches.iter().filter(|b| b.regime == regime).collect();
            assert_eq!(mine.len(), 2, "{regime:?}: {mine:?}");
            let trivial = mine.iter().find(|b| b.trivial).unwrap();
            let first = &trivial.points[0];
            let last = trivial.points.last().unwrap();
            assert!(near(first.value, 1e-8) && near(last.value, 1e-4));
            let bp: Vec<_> = trivial
                .events()
                .filter(|(_, e)| *e == Event::Branch)
                .collect();
            assert_eq!(bp.len(), 1, "{:?}", trivial.events().collect::<Vec<_>>());
            assert!(near(bp[0].0.value, k_star), "{} vs {k_star}", bp[0].0.value);
            assert_eq!(first.stability, Stability::Stable);
            assert_eq!(last.stability, Stability::Unstable);
            let other = mine.iter().find(|b| !b.trivial).unwrap();
            let ends: Vec<_> = other
                .events()
                .filter(|(_, e)| *e == Event::BoundaryTrivial)
                .collect();
            assert_eq!(ends.len(), 1);
            assert!(
                near(ends[0].0.value, k_star),
                "{} vs {k_star}",
                ends[0].0.value
            );
            assert!(near(other.points.last().unwrap().value, 1e-4));
            assert!(
                other
                    .points
                    .iter()
                    .all(|p| p.event.is_some() || p.stability == Stability::Stable)
            );
            assert!(
                other
                    .events()
                    .all(|(_, e)| e != Event::Fold && e != Event::Hopf)
            );
        }
        let csv = branches_csv(&spec, &branches);
        assert!(csv.starts_with("branch,regime,cells.k_g,phi_n"));
        assert!(csv.contains(",branch\n") && csv.contains("boundary(trivial)"));
        let svg = bifurcation_svg("default", &spec, &branches, Some(1e-5));
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("stroke-dasharray=\"7,4\""));
    }

    #[test]
    fn continuation_marks_the_oxygen_switch() {
        // Continuing in c_ext across c_thr: every branch that spans it marks H_c switching
        // there (the regime is held along a branch, so its self-consistency changes).
        let p = Params::default();
        let spec = Continuation {
            key: "culture.c_ext".into(),
            lo: 1e-6,
            hi: 6.4e-6,
            scale: Scale::Linear,
        };
        let branches = continue_branches(&p, &spec, &Tracing::default());
        let switches: Vec<f64> = branches
            .iter()
            .flat_map(|b| b.events().map(|(p, e)| (p.value, e)))
            .filter(|(_, e)| *e == Event::SwitchOxygen)
            .map(|(v, _)| v)
            .collect();
        assert!(switches.len() >= 4, "{switches:?}");
        for v in switches {
            assert!((v / 1.6e-6 - 1.0).abs() < 1e-6, "{v}");
        }
    }

    /// f_n = k (s − 1/2 − 4 (φ_n − 0.3)²), f_v = k (0.1 − φ_v), f_q = −k φ_q, f_ECM = −k φ_ECM:
    /// a fold at s = 1/2, φ_n = 0.3; the upper branch stable, the lower one unstable and
    /// leaving the admissible set where φ_n = 0 (s = 0.86).
    struct Toy;

    const TOY_K: f64 = 1e-5;

    impl Family for Toy {
        fn rhs(&self, phi: &Vector4<f64>, s: f64) -> Vector4<f64> {
            let d = phi[N] - 0.3;
            Vector4::new(s - 0.5 - 4.0 * d * d, 0.1 - phi[V], -phi[Q], -phi[ECM]) * TOY_K
        }
        fn jacobian(&self, phi: &Vector4<f64>, _s: f64) -> Matrix4<f64> {
            let mut j =
                Matrix4::from_diagonal(&Vector4::new(-8.0 * (phi[N] - 0.3), -1.0, -1.0, -1.0));
            j *= TOY_K;
            j
        }
        fn rate_scale(&self, _s: f64) -> f64 {
            TOY_K
        }
        fn margins(&self, _phi: &Vector4<f64>, _s: f64) -> [f64; 2] {
            [1.0, 1.0]
        }
        fn self_consistent(&self, _phi: &Vector4<f64>, _s: f64) -> bool {
            true
        }
        fn value(&self, s: f64) -> f64 {
            s
        }
    }

    #[test]
    fn continuation_turns_at_a_fold_and_marks_it() {
        let tracer = Tracer {
            family: Toy,
            scale: TOY_K,
            trivial: false,
        };
        let top = 0.3 + (0.5f64 / 4.0).sqrt();
        let seed = Vector5::new(top, 0.1, 0.0, 0.0, 1.0);
        let points = tracer.branch(seed, &Tracing::default());
        let events: Vec<(Event, f64, f64)> = points
            .iter()
            .filter_map(|p| p.event.map(|e| (e, p.s, p.phi[N])))
            .collect();
        // In order of arclength: from the lower branch's end through the fold to the seed.
        assert_eq!(events.len(), 2, "{events:?}");
        assert_eq!(events[0].0, Event::BoundaryFraction(N));
        assert!((events[0].1 - 0.86).abs() < 1e-8, "{events:?}");
        assert_eq!(events[1].0, Event::Fold);
        assert!((events[1].1 - 0.5).abs() < 1e-9 && (events[1].2 - 0.3).abs() < 1e-6);
        assert_eq!(points[0].stability, Stability::Unstable);
        assert_eq!(points.last().unwrap().stability, Stability::Stable);
        assert_eq!(points.last().unwrap().s, 1.0);
        // Every point solves the toy.
        for p in &points {
            assert!(Toy.rhs(&p.phi, p.s).amax() <= 1e-9 * TOY_K, "{p:?}");
        }
    }
}
