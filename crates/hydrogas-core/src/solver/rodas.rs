//! Rosenbrock methods of the RODAS family: 6 stages, order 4(3), L-stable
//! and stiffly accurate, with an order-3 dense output (Hairer and Wanner,
//! "Solving Ordinary Differential Equations II", 2nd ed., 1996, section IV.7).
//! Two coefficient sets: RODAS4 (Hairer and Wanner's) and RODAS4P
//! (Steinebach's), the default, which keeps its order where a mode's `h lambda`
//! is neither small nor large, the regime of the unit's chamber and
//! floating-piston modes: on the paper's test plan it takes 5 to 20 % fewer
//! steps at the same force error (examples/methods.rs; README, design).
//!
//! In the W-transformed form each stage solves
//! `(I/(h gamma) - J) k_i = f(t + c_i h, y + sum_j a_ij k_j) + sum_j (c_ij/h) k_j + h d_i f_t`,
//! the new state is `y + sum a_6j k_j + k_6` and `k_6` alone is the error estimate.

use super::{Lu, Observer, OdeSystem, SolverFailure, SolverOptions, SolverStats};

/// The coefficients of a 6-stage, stiffly accurate Rosenbrock method of
/// the RODAS family in Hairer and Wanner's W-transformed form, with its
/// order-3 dense output `y(theta) = (1 - theta) y0 + theta (y1 + (1 - theta) (sum h2_j k_j + theta sum h3_j k_j))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tableau {
    pub name: &'static str,
    pub gamma: f64,
    /// Stage abscissae `c_2, c_3, c_4` (`c_5 = c_6 = 1`).
    pub c: [f64; 3],
    /// `d_1 .. d_4`, the weights of `f_t` (`d_5 = d_6 = 0`).
    pub d: [f64; 4],
    /// `a_21; a_31 a_32; a_41 .. a_43; a_51 .. a_54`, row by row.
    pub a: [f64; 10],
    /// `C_21; C_31 C_32; ...; C_61 .. C_65`, row by row.
    pub cc: [f64; 15],
    pub h2: [f64; 5],
    pub h3: [f64; 5],
}

/// RODAS4 (Hairer and Wanner, 1996, section IV.7; the `RODAS` code's set 1).
pub const RODAS4: Tableau = Tableau {
    name: "RODAS4",
    gamma: 0.25,
    c: [0.386, 0.21, 0.63],
    d: [0.25, -0.1043, 0.1035, -0.036_200_000_000_000_23],
    a: [
        1.544,
        0.946_678_528_081_582_6, 0.255_701_169_898_328_4,
        3.314_825_187_068_521, 2.896_124_015_972_201, 0.998_641_913_997_781_7,
        1.221_224_509_226_641, 6.019_134_481_288_629, 12.537_083_329_320_87, -0.687_886_036_105_895,
    ],
    cc: [
        -5.6688,
        -2.430_093_356_833_875, -0.206_359_915_709_191_5,
        -0.107_352_905_815_137_5, -9.594_562_251_023_355, -20.470_286_148_096_16,
        7.496_443_313_967_647, -10.246_804_314_643_52, -33.999_903_528_199_05, 11.708_908_932_061_6,
        8.083_246_795_921_522, -7.981_132_988_064_893, -31.521_594_328_743_71, 16.319_305_431_231_36, -6.058_818_238_834_054,
    ],
    h2: [10.126_235_083_445_86, -7.487_995_877_610_167, -34.800_918_615_557_47, -7.992_771_707_568_823, 1.025_137_723_295_662],
    h3: [-0.676_280_339_280_125_3, 6.087_714_651_680_015, 16.430_843_208_924_78, 24.767_225_114_183_86, -6.594_389_125_716_872],
};

/// RODAS4P (Steinebach, 1995, "Order-reduction of ROW-methods for DAEs and
/// method of lines applications", TH Darmstadt preprint 1741): RODAS4's
/// structure with coefficients that keep order 4 on the Prothero-Robinson
/// problem `y' = lambda (y - g(t)) + g'(t)` for any `h lambda`.
pub const RODAS4P: Tableau = Tableau {
    name: "RODAS4P",
    gamma: 0.25,
    c: [0.75, 0.21, 0.63],
    d: [0.25, -0.5, -0.023_504, -0.0362],
    a: [
        3.0,
        1.831_036_793_486_759, 0.495_518_396_743_379_5,
        2.304_376_582_692_669, -0.052_492_752_457_430_01, -1.176_798_761_832_782,
        -7.170_454_962_423_024, -4.741_636_671_481_785, -16.310_026_313_309_71, -1.062_004_044_111_401,
    ],
    cc: [
        -12.0,
        -8.791_795_173_947_035, -2.207_865_586_973_518,
        10.817_930_568_571_53, 6.780_270_611_428_266, 19.534_859_446_424_1,
        34.190_950_067_496_76, 15.496_711_537_259_63, 54.747_608_759_641_3, 14.160_053_921_485_34,
        34.626_058_309_305_32, 15.300_849_761_144_73, 56.999_555_786_626_67, 18.408_070_097_930_95, -5.714_285_714_285_717,
    ],
    h2: [25.098_767_037_085_89, 11.620_131_043_618_67, 28.491_483_077_146_26, -5.664_021_568_594_133, 0.0],
    h3: [1.638_054_557_396_973, -0.737_361_980_667_874_8, 8.477_918_219_238_99, 15.992_531_487_795_2, -1.882_352_941_176_471],
};

/// Step-size controller bounds and safety factor (Hairer's defaults).
pub(super) const SAFETY: f64 = 0.9;
pub(super) const MAX_SHRINK: f64 = 5.0;
pub(super) const MAX_GROW: f64 = 6.0;

/// Integrates `sys`, a system of `N` states with a dense Jacobian (its stage
/// matrix factorised by [`Lu`]), as [`integrate`] does any [`Rosenbrock`] system.
pub fn solve<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t0: f64,
    y0: [f64; N],
    atol: &[f64; N],
    sample_times: &[f64],
    opts: &SolverOptions,
    observer: impl Observer<N>,
) -> Result<SolverStats, SolverFailure> {
    integrate(&Fixed::<S, N>(sys), t0, y0, atol, sample_times, opts, FixedWatch(observer))
}

/// What the integrator needs of a system: its states' storage, its
/// right-hand side and Jacobian, and the solution of the stage equations
/// `(I/(h gamma) - J) x = b`. A small system of `N` states is an
/// [`OdeSystem`] (dense Jacobian, [`Lu`]); a larger one supplies its own
/// storage (a `Vec`) and a linear solve that uses its structure (a
/// vehicle's stations couple only through the hull: block elimination).
pub trait Rosenbrock {
    /// A state vector (`[f64; N]`, `Vec<f64>`).
    type State: Clone + AsRef<[f64]> + AsMut<[f64]>;
    /// The Jacobian as the system stores it.
    type Jacobian;
    /// A factorised stage matrix.
    type Factor;
    /// A state vector of zeros.
    fn zeros(&self) -> Self::State;
    /// Storage for a Jacobian.
    fn new_jacobian(&self) -> Self::Jacobian;
    fn rhs(&self, t: f64, y: &Self::State, dy: &mut Self::State);
    fn jacobian(&self, t: f64, y: &Self::State, jac: &mut Self::Jacobian);
    /// `d f / d t` at fixed `y`, `f = f(t, y)` already known.
    fn time_derivative(&self, t: f64, y: &Self::State, f: &Self::State, dfdt: &mut Self::State);
    /// Storage for a factorised stage matrix.
    fn new_factor(&self) -> Self::Factor;
    /// Factorises `diag I - J` into `lu`; false when it is singular (the step is retried smaller).
    fn factor(&self, jac: &Self::Jacobian, diag: f64, lu: &mut Self::Factor) -> bool;
    /// Solves the factorised system in place.
    fn solve_factored(&self, lu: &Self::Factor, b: &mut Self::State);
    /// As [`OdeSystem::relative_weights`].
    fn relative_weights(&self) -> Self::State;
    /// As [`OdeSystem::project`].
    fn project(&self, _t: f64, _y: &mut Self::State) {}
    /// As [`OdeSystem::domain_error`].
    fn domain_error(&self, _t: f64, _y: &Self::State) -> Option<String> {
        None
    }
    /// As [`OdeSystem::collapse_reason`].
    fn collapse_reason(&self, _t: f64, _y: &Self::State) -> Option<String> {
        None
    }
}

/// An observer of a [`Rosenbrock`] system's states: [`Observer`] for any storage.
pub trait Watch<V> {
    fn sample(&mut self, k: usize, t: f64, y: &V);
    fn step(&mut self, _t: f64, _y: &V) {}
    /// Why the solve must end at the step just seen, if it must: the model has left its
    /// domain for good (a chamber emptied), so that going on would only shrink the steps to
    /// nothing. Asked after every accepted step (after [`Self::step`]); the solve then fails
    /// there with this reason, at once.
    fn halt(&mut self) -> Option<String> {
        None
    }
}

impl<V, W: Watch<V>> Watch<V> for &mut W {
    fn sample(&mut self, k: usize, t: f64, y: &V) {
        (**self).sample(k, t, y)
    }
    fn step(&mut self, t: f64, y: &V) {
        (**self).step(t, y)
    }
    fn halt(&mut self) -> Option<String> {
        (**self).halt()
    }
}

/// An [`OdeSystem`] of `N` states as a [`Rosenbrock`] system: arrays, dense LU.
pub(super) struct Fixed<'a, S, const N: usize>(pub(super) &'a S);

impl<const N: usize, S: OdeSystem<N>> Rosenbrock for Fixed<'_, S, N> {
    type State = [f64; N];
    type Jacobian = [[f64; N]; N];
    type Factor = Lu<N>;
    #[inline(always)]
    fn zeros(&self) -> [f64; N] {
        [0.0; N]
    }
    fn new_jacobian(&self) -> [[f64; N]; N] {
        [[0.0; N]; N]
    }
    #[inline(always)]
    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]) {
        self.0.rhs(t, y, dy)
    }
    #[inline(always)]
    fn jacobian(&self, t: f64, y: &[f64; N], jac: &mut [[f64; N]; N]) {
        self.0.jacobian(t, y, jac)
    }
    #[inline(always)]
    fn time_derivative(&self, t: f64, y: &[f64; N], f: &[f64; N], dfdt: &mut [f64; N]) {
        self.0.time_derivative(t, y, f, dfdt)
    }
    fn new_factor(&self) -> Lu<N> {
        Lu::identity()
    }
    #[inline(always)]
    fn factor(&self, jac: &[[f64; N]; N], diag: f64, lu: &mut Lu<N>) -> bool {
        let mut m = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..N {
                m[i][j] = -jac[i][j];
            }
            m[i][i] += diag;
        }
        match Lu::factor(m) {
            Some(f) => {
                *lu = f;
                true
            }
            None => false,
        }
    }
    #[inline(always)]
    fn solve_factored(&self, lu: &Lu<N>, b: &mut [f64; N]) {
        lu.solve(b)
    }
    fn relative_weights(&self) -> [f64; N] {
        self.0.relative_weights()
    }
    #[inline(always)]
    fn project(&self, t: f64, y: &mut [f64; N]) {
        self.0.project(t, y)
    }
    #[inline(always)]
    fn domain_error(&self, t: f64, y: &[f64; N]) -> Option<String> {
        self.0.domain_error(t, y)
    }
    fn collapse_reason(&self, t: f64, y: &[f64; N]) -> Option<String> {
        self.0.collapse_reason(t, y)
    }
}

/// An [`Observer`] of `N` states as a [`Watch`].
pub(super) struct FixedWatch<O>(pub(super) O);

impl<const N: usize, O: Observer<N>> Watch<[f64; N]> for FixedWatch<O> {
    #[inline(always)]
    fn sample(&mut self, k: usize, t: f64, y: &[f64; N]) {
        self.0.sample(k, t, y)
    }
    #[inline(always)]
    fn step(&mut self, t: f64, y: &[f64; N]) {
        self.0.step(t, y)
    }
}

/// Integrates any [`Rosenbrock`] system from `(t0, y0)` through the
/// increasing `sample_times` (all `>= t0`) and hands `observer` the state at
/// each one, in order, and after each accepted step. Samples inside a step
/// come from the method's dense output. `atol` holds one tolerance a state.
pub fn integrate<S: Rosenbrock>(
    sys: &S,
    t0: f64,
    y0: S::State,
    atol: &[f64],
    sample_times: &[f64],
    opts: &SolverOptions,
    mut observer: impl Watch<S::State>,
) -> Result<SolverStats, SolverFailure> {
    let mut stats = SolverStats::default();
    let Some((mut frame, rtol)) = Frame::begin(sys, t0, &y0, sample_times, opts, &mut observer)? else { return Ok(stats) };
    let (t_end, span) = (frame.t_end, frame.span);
    let mut t = t0;
    let mut y = y0;
    let mut f0 = sys.zeros();
    sys.rhs(t, &y, &mut f0);
    stats.rhs_evals += 1;
    let guess = if opts.first_step > 0.0 { opts.first_step } else { initial_step(y.as_ref(), f0.as_ref(), atol, rtol.as_ref()) };
    let mut h = guess.min(opts.h_max).min(span);
    let mut last_domain_error: Option<String> = None;
    let mut rejected_last = false;
    let mut control = Controller::new(3);

    let mut jac = sys.new_jacobian();
    let mut dfdt = sys.zeros();
    // Every vector a step needs, made once: a step then allocates nothing.
    let mut w = Work {
        k: std::array::from_fn(|_| sys.zeros()),
        yi: sys.zeros(),
        fi: sys.zeros(),
        y_new: sys.zeros(),
        ys: sys.zeros(),
        c2: sys.zeros(),
        c3: sys.zeros(),
        lu: sys.new_factor(),
    };
    while t < t_end {
        let (last, wanted) = frame.step_from(sys, t, &y, &mut h, &stats, opts, &mut last_domain_error)?;
        // A rejected step retries from the same (t, y): its Jacobian still holds.
        if !rejected_last {
            sys.jacobian(t, &y, &mut jac);
            sys.time_derivative(t, &y, &f0, &mut dfdt);
            stats.jacobian_evals += 1;
        }

        let err = match rodas_step(sys, t, &y, &f0, &jac, &dfdt, h, opts.method, &mut stats, &mut w, atol, &rtol) {
            Ok(norm) => {
                if let Some(reason) = sys.domain_error(t + h, &w.y_new) {
                    last_domain_error = Some(reason);
                    f64::INFINITY
                } else {
                    norm
                }
            }
            Err(reason) => {
                last_domain_error = Some(reason);
                f64::INFINITY
            }
        };

        if !err.is_finite() {
            stats.rejected_steps += 1;
            rejected_last = true;
            h *= 0.25;
            continue;
        }
        if err <= 1.0 {
            let fac = control.accept(h, err);
            let t_new = if last { t_end } else { t + h };
            sys.project(t_new, &mut w.y_new);
            if frame.sample_before(sample_times, t_new) {
                dense_sums(opts.method, &w.k, &mut w.c2, &mut w.c3);
                let Work { c2, c3, y_new, ys, .. } = &mut w;
                frame.samples_to(sys, sample_times, t, h, t_new, ys, &mut observer, |theta, out| dense_at(&y, y_new, c2, c3, theta, out));
            }
            t = t_new;
            std::mem::swap(&mut y, &mut w.y_new);
            observer.step(t, &y);
            stats.accepted_steps += 1;
            if let Some(reason) = observer.halt() {
                return Err(failure(t, &y, reason));
            }
            sys.rhs(t, &y, &mut f0);
            stats.rhs_evals += 1;
            (h, stats.next_step) = next_step(h, fac, opts.h_max, rejected_last, last, wanted);
            rejected_last = false;
            last_domain_error = None;
        } else {
            stats.rejected_steps += 1;
            h = control.reject(h, err, stats.accepted_steps == 0 && !rejected_last);
            rejected_last = true;
        }
    }
    frame.finish(sample_times, &y, &mut observer);
    Ok(stats)
}

/// What a solve of either integrator (this one, [`super::integrate_esdirk`]) keeps for its
/// whole run: its end, its smallest step, the next sample to hand out.
pub(super) struct Frame {
    pub(super) t_end: f64,
    pub(super) span: f64,
    pub(super) h_min: f64,
    pub(super) next: usize,
}

impl Frame {
    /// Checks the start state and hands out the samples at `t0`; with the relative
    /// tolerances (`rtol` times each state's weight), or `None` when there are no samples.
    pub(super) fn begin<S: Rosenbrock>(
        sys: &S,
        t0: f64,
        y0: &S::State,
        sample_times: &[f64],
        opts: &SolverOptions,
        observer: &mut impl Watch<S::State>,
    ) -> Result<Option<(Self, S::State)>, SolverFailure> {
        let Some(&t_end) = sample_times.last() else { return Ok(None) };
        if let Some(reason) = sys.domain_error(t0, y0) {
            return Err(failure(t0, y0, reason));
        }
        let mut rtol = sys.relative_weights();
        for r in rtol.as_mut() {
            *r *= opts.rtol;
        }
        let mut next = 0;
        while next < sample_times.len() && sample_times[next] <= t0 {
            observer.sample(next, sample_times[next], y0);
            next += 1;
        }
        Ok(Some((Frame { t_end, span: t_end - t0, h_min: 1e-14 * t_end.abs().max(1.0), next }, rtol)))
    }

    /// Before a step of `h` from `(t, y)`: fails when the budget is spent or the step too small
    /// (with the model's reason, else the last step's domain error, else the error test's);
    /// else cuts `h` to end on the last sample if it (nearly) reaches it, and returns whether it
    /// does and the step wanted before the cut.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn step_from<S: Rosenbrock>(
        &self,
        sys: &S,
        t: f64,
        y: &S::State,
        h: &mut f64,
        stats: &SolverStats,
        opts: &SolverOptions,
        last_domain_error: &mut Option<String>,
    ) -> Result<(bool, f64), SolverFailure> {
        if stats.accepted_steps + stats.rejected_steps >= opts.step_budget {
            return Err(failure(t, y, format!("step budget of {} steps exhausted", opts.step_budget)));
        }
        if *h < self.h_min {
            let why = sys.collapse_reason(t, y).or(last_domain_error.take()).unwrap_or_else(|| "error test failed repeatedly".into());
            return Err(failure(t, y, format!("step size fell below {} s ({why})", crate::error::human(self.h_min))));
        }
        let wanted = *h;
        let last = t + *h >= self.t_end - 1e-12 * self.span;
        if last {
            *h = self.t_end - t;
        }
        Ok((last, wanted))
    }

    /// Whether a sample falls at or before `t_new`.
    #[inline(always)]
    pub(super) fn sample_before(&self, sample_times: &[f64], t_new: f64) -> bool {
        self.next < sample_times.len() && sample_times[self.next] <= t_new
    }

    /// Hands out the samples at or before `t_new`, the end of an accepted step of `h` from `t`,
    /// each `interpolate(theta, ys)` at its fraction `theta` of the step, projected.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn samples_to<S: Rosenbrock>(
        &mut self,
        sys: &S,
        sample_times: &[f64],
        t: f64,
        h: f64,
        t_new: f64,
        ys: &mut S::State,
        observer: &mut impl Watch<S::State>,
        mut interpolate: impl FnMut(f64, &mut S::State),
    ) {
        while self.sample_before(sample_times, t_new) {
            let k = self.next;
            interpolate(((sample_times[k] - t) / h).clamp(0.0, 1.0), ys);
            sys.project(sample_times[k], ys);
            observer.sample(k, sample_times[k], ys);
            self.next += 1;
        }
    }

    /// Hands out the samples left at the end, `y`.
    pub(super) fn finish<V>(&mut self, sample_times: &[f64], y: &V, observer: &mut impl Watch<V>) {
        while self.next < sample_times.len() {
            observer.sample(self.next, sample_times[self.next], y);
            self.next += 1;
        }
    }
}

/// A solve's failure at `(t, y)`.
pub(super) fn failure<V: AsRef<[f64]>>(t: f64, y: &V, reason: String) -> SolverFailure {
    SolverFailure { time: t, state: y.as_ref().to_vec(), reason }
}

/// The step-size controller of both integrators, for an error estimate of order `q + 1`
/// (the embedded method's order `q`): the elementary controller with Gustafsson's predictive
/// one after an accepted step, and after a second rejection the order the error showed.
pub(super) struct Controller {
    embedded_order: i32,
    /// `(h, err)` of the previous accepted step.
    accepted_before: Option<(f64, f64)>,
    /// `(h, err)` of the last rejection from this `(t, y)`.
    rejected_before: Option<(f64, f64)>,
}

impl Controller {
    pub(super) fn new(embedded_order: i32) -> Self {
        Controller { embedded_order, accepted_before: None, rejected_before: None }
    }

    /// `x^(1/(q+1))`.
    #[inline(always)]
    fn root(&self, x: f64) -> f64 {
        if self.embedded_order == 3 {
            x.sqrt().sqrt()
        } else {
            x.powf(1.0 / (self.embedded_order as f64 + 1.0))
        }
    }

    /// After an accepted step of `h` (`err <= 1`): what `h` is divided by for the next one.
    #[inline(always)]
    pub(super) fn accept(&mut self, h: f64, err: f64) -> f64 {
        let mut fac = (self.root(err) / SAFETY).clamp(1.0 / MAX_GROW, MAX_SHRINK);
        // Gustafsson's predictive controller damps step-size oscillation.
        if let Some((h_prev, err_prev)) = self.accepted_before {
            let gus = (h_prev / h) * self.root(err * err / err_prev) / SAFETY;
            fac = fac.max(gus.clamp(1.0 / MAX_GROW, MAX_SHRINK));
        }
        self.accepted_before = Some((h, err.max(1e-2)));
        self.rejected_before = None;
        fac
    }

    /// After a rejected step of `h` (`err > 1`): the step to try instead (a tenth when it
    /// was the solve's first try).
    #[inline(always)]
    pub(super) fn reject(&mut self, h: f64, err: f64, first: bool) -> f64 {
        let fac = (self.root(err) / SAFETY).clamp(1.0 / MAX_GROW, MAX_SHRINK);
        let h_new = if first { h * 0.1 } else { h / fac.max(shrink_from_observed_order(self.rejected_before, h, err)) };
        self.rejected_before = Some((h, err));
        h_new
    }
}

/// The step after an accepted one of `h` whose controller asked `h / fac` (no larger after a
/// rejection), and what [`SolverStats::next_step`] then reports (at the end, the step wanted
/// before it was cut to land there).
#[inline(always)]
pub(super) fn next_step(h: f64, fac: f64, h_max: f64, rejected_last: bool, last: bool, wanted: f64) -> (f64, f64) {
    let mut h_new = (h / fac).min(h_max);
    if rejected_last {
        h_new = h_new.min(h);
    }
    (h_new, if last { h_new.max(wanted.min(h_max)) } else { h_new })
}

/// The vectors of a step, kept from step to step.
struct Work<S: Rosenbrock> {
    k: [S::State; 6],
    yi: S::State,
    fi: S::State,
    y_new: S::State,
    ys: S::State,
    c2: S::State,
    c3: S::State,
    lu: S::Factor,
}

/// One step of size `h` of the method `tab`: the new state into `w.y_new`, the six stage vectors
/// into `w.k`; returns the error norm ([`error_norm`] of `k_6`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn rodas_step<S: Rosenbrock>(
    sys: &S,
    t: f64,
    y: &S::State,
    f0: &S::State,
    jac: &S::Jacobian,
    dfdt: &S::State,
    h: f64,
    tab: &Tableau,
    stats: &mut SolverStats,
    w: &mut Work<S>,
    atol: &[f64],
    rtol: &S::State,
) -> Result<f64, String> {
    if !sys.factor(jac, 1.0 / (h * tab.gamma), &mut w.lu) {
        return Err("singular stage matrix".to_string());
    }
    stats.decompositions += 1;
    let inv_h = 1.0 / h;
    lincomb(w.k[0].as_mut(), Some(f0.as_ref()), [], [], Some((h * tab.d[0], dfdt.as_ref())));
    sys.solve_factored(&w.lu, &mut w.k[0]);
    let (a, c) = (&tab.a, &tab.cc);
    let Work { k, yi, fi, y_new, lu, .. } = w;
    let mut st = Stage { sys, lu, t, h, inv_h, y, dfdt, stats, yi, fi };
    st.run(k, 1, [a[0]], [c[0]], tab.c[0], Some(tab.d[1]));
    st.run(k, 2, [a[1], a[2]], [c[1], c[2]], tab.c[1], Some(tab.d[2]));
    st.run(k, 3, [a[3], a[4], a[5]], [c[3], c[4], c[5]], tab.c[2], Some(tab.d[3]));
    // Stages 5 and 6 carry no `f_t` (`d_5 = d_6 = 0`).
    st.run(k, 4, [a[6], a[7], a[8], a[9]], [c[6], c[7], c[8], c[9]], 1.0, None);
    // Stiffly accurate: stage 6's point is the embedded solution y + sum a_5j k_j + k_5.
    st.run(k, 5, [a[6], a[7], a[8], a[9], 1.0], [c[10], c[11], c[12], c[13], c[14]], 1.0, None);
    st.stats.linear_solves += 6;
    // The new state `y + sum a_5j k_j + k_5 + k_6`: stage 6's point (still in `yi`, its sum
    // in the same order) and k_6, in one pass with the error norm of `k_6`.
    let [.., k6] = &*k;
    let (finite, norm) = new_state(y_new, yi, k6, y, atol, rtol);
    if !finite {
        return Err("non-finite state in a stage".into());
    }
    Ok(norm)
}

/// `out = base + sum_j coefs[j] ks[j] (+ e x)`, each state's sum in the order of the terms
/// (`base` `None`: from 0), the states two at a time (no loop set-up to amortise over a
/// vehicle's few tens of states), the width `M` known to the compiler.
#[inline(always)]
fn lincomb<const M: usize>(out: &mut [f64], base: Option<&[f64]>, coefs: [f64; M], ks: [&[f64]; M], tail: Option<(f64, &[f64])>) {
    let n = out.len();
    // Every slice cut to the state's length: no bounds checks in the loop.
    let base = base.map(|b| &b[..n]);
    let ks = ks.map(|k| &k[..n]);
    let tail = tail.map(|(e, x)| (e, &x[..n]));
    let mut i = 0;
    while i + 1 < n {
        let (u, v) = (term(i, base, coefs, ks, tail), term(i + 1, base, coefs, ks, tail));
        out[i] = u;
        out[i + 1] = v;
        i += 2;
    }
    if i < n {
        out[i] = term(i, base, coefs, ks, tail);
    }
}

/// State `i` of [`lincomb`].
#[inline(always)]
fn term<const M: usize>(i: usize, base: Option<&[f64]>, coefs: [f64; M], ks: [&[f64]; M], tail: Option<(f64, &[f64])>) -> f64 {
    let mut sum = match base {
        Some(b) => b[i],
        None => 0.0,
    };
    for j in 0..M {
        sum += coefs[j] * ks[j][i];
    }
    match tail {
        Some((e, x)) => sum + e * x[i],
        None => sum,
    }
}

/// The first `M` of the stage vectors as slices.
#[inline(always)]
fn first<V: AsRef<[f64]>, const M: usize>(k: &[V]) -> [&[f64]; M] {
    std::array::from_fn(|j| k[j].as_ref())
}

/// `y_new = yi + k_last` and, in the same pass, whether it is finite and [`error_norm`] of
/// `k_last` (the same sums in the same order).
#[inline(always)]
fn new_state<V: AsRef<[f64]> + AsMut<[f64]>>(y_new: &mut V, yi: &V, k_last: &V, y: &V, atol: &[f64], rtol: &V) -> (bool, f64) {
    let o = y_new.as_mut();
    let n = o.len();
    let (yi, e, y, atol, rtol) = (&yi.as_ref()[..n], &k_last.as_ref()[..n], &y.as_ref()[..n], &atol[..n], &rtol.as_ref()[..n]);
    // `v * 0` is NaN exactly where `v` is not finite.
    let (mut nan, mut sum) = (0.0, 0.0);
    for i in 0..n {
        let v = yi[i] + e[i];
        o[i] = v;
        nan += v * 0.0;
        // The larger magnitude (`f64::max` but for NaN, which `nan` reports).
        let (a, b) = (y[i].abs(), v.abs());
        let scale = atol[i] + rtol[i] * if a >= b { a } else { b };
        sum += (e[i] / scale).powi(2);
    }
    (nan == 0.0, (sum / n as f64).sqrt())
}

/// What every stage after the first shares.
struct Stage<'a, S: Rosenbrock> {
    sys: &'a S,
    lu: &'a S::Factor,
    t: f64,
    h: f64,
    inv_h: f64,
    y: &'a S::State,
    dfdt: &'a S::State,
    stats: &'a mut SolverStats,
    yi: &'a mut S::State,
    fi: &'a mut S::State,
}

impl<S: Rosenbrock> Stage<'_, S> {
    /// Stage `i`: `k_i = M^-1 (f(t + c_i h, y + sum a_ij k_j) + sum (c_ij / h) k_j + h d_i f_t)`.
    #[inline(always)]
    fn run<const M: usize>(&mut self, k: &mut [S::State; 6], i: usize, a: [f64; M], c: [f64; M], ci: f64, d: Option<f64>) {
        lincomb(self.yi.as_mut(), Some(self.y.as_ref()), a, first(k), None);
        self.sys.rhs(self.t + ci * self.h, self.yi, self.fi);
        self.stats.rhs_evals += 1;
        let (done, rest) = k.split_at_mut(i);
        let r = &mut rest[0];
        let tail = d.map(|d| (self.h * d, self.dfdt.as_ref()));
        lincomb(r.as_mut(), Some(self.fi.as_ref()), c.map(|c| c * self.inv_h), first(done), tail);
        self.sys.solve_factored(self.lu, r);
    }
}

/// The order-3 dense output's two stage sums on a step, formed once a step
/// however many samples fall inside it: `c2 = sum h2_j k_j`, `c3 = sum h3_j k_j`.
fn dense_sums<V: AsRef<[f64]> + AsMut<[f64]>>(tab: &Tableau, k: &[V; 6], c2: &mut V, c3: &mut V) {
    lincomb(c2.as_mut(), None, tab.h2, first(k), None);
    lincomb(c3.as_mut(), None, tab.h3, first(k), None);
}

/// `y(theta) = (1 - theta) y0 + theta (y1 + (1 - theta) (c2 + theta c3))`, `theta` in [0, 1].
fn dense_at<V: AsRef<[f64]> + AsMut<[f64]>>(y0: &V, y1: &V, c2: &V, c3: &V, theta: f64, out: &mut V) {
    let s1 = 1.0 - theta;
    let (y0, y1, c2, c3) = (y0.as_ref(), y1.as_ref(), c2.as_ref(), c3.as_ref());
    for (n, o) in out.as_mut().iter_mut().enumerate() {
        *o = y0[n] * s1 + theta * (y1[n] + s1 * (c2[n] + theta * c3[n]));
    }
}

/// The shrink factor a second rejection from the same point asks for when
/// the error fell slower than `h^4` between the two tries (`err ~ h^q`, `q`
/// observed): where a step straddles the turn of the orifice's square root
/// the estimate hardly moves with `h`, and shrinking by `err^(1/4)` alone
/// took ten rejections to get through; by the observed `q`, two or three.
pub(super) fn shrink_from_observed_order(before: Option<(f64, f64)>, h: f64, err: f64) -> f64 {
    let Some((h_before, err_before)) = before else { return 1.0 };
    let q = (err_before / err).ln() / (h_before / h).ln();
    if !(q.is_finite() && q < 4.0) {
        return 1.0;
    }
    (err.powf(1.0 / q.max(0.5)) / SAFETY).min(MAX_SHRINK)
}

/// Root-mean-square of the error estimate weighted by `atol + rtol |y|`.
#[inline(always)]
pub(super) fn error_norm(y: &[f64], y_new: &[f64], err: &[f64], atol: &[f64], rtol: &[f64]) -> f64 {
    let n = y.len();
    // Every slice cut to the state's length (known to the compiler for arrays): no bounds checks in the loop.
    let (y_new, err, atol, rtol) = (&y_new[..n], &err[..n], &atol[..n], &rtol[..n]);
    let sum: f64 = (0..n)
        .map(|i| {
            let scale = atol[i] + rtol[i] * y[i].abs().max(y_new[i].abs());
            (err[i] / scale).powi(2)
        })
        .sum();
    (sum / n as f64).sqrt()
}

/// A first step from the weighted sizes of `y` and `f` (Hairer's heuristic).
pub(super) fn initial_step(y: &[f64], f: &[f64], atol: &[f64], rtol: &[f64]) -> f64 {
    let (mut dy, mut df) = (0.0, 0.0);
    let n = y.len();
    for i in 0..n {
        let scale = atol[i] + rtol[i] * y[i].abs();
        dy += (y[i] / scale).powi(2);
        df += (f[i] / scale).powi(2);
    }
    let (dy, df) = ((dy / n as f64).sqrt(), (df / n as f64).sqrt());
    if dy < 1e-5 || df < 1e-5 { 1e-6 } else { (0.01 * dy / df).min(1e-3) }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::solver::samples;

    /// Van der Pol with eps = 1e-6 from (2, -0.66) to t = 2, the classic stiff
    /// test, against `y1(2) = 1.706167732170469` (Hairer-Wanner II's reference run).
    pub(in crate::solver) struct VanDerPol {
        pub(in crate::solver) eps: f64,
    }
    impl OdeSystem<2> for VanDerPol {
        fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
            dy[0] = y[1];
            dy[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / self.eps;
        }
        fn jacobian(&self, _t: f64, y: &[f64; 2], j: &mut [[f64; 2]; 2]) {
            *j = [[0.0, 1.0], [(-2.0 * y[0] * y[1] - 1.0) / self.eps, (1.0 - y[0] * y[0]) / self.eps]];
        }
        fn time_derivative(&self, _t: f64, _y: &[f64; 2], _f: &[f64; 2], d: &mut [f64; 2]) {
            *d = [0.0; 2];
        }
    }

    /// y' = -lambda (y - cos t) - sin t has the exact solution y = cos t
    /// for y(0) = 1: stiff, and non-autonomous, so it exercises `f_t`.
    pub(in crate::solver) struct Prothero {
        pub(in crate::solver) lambda: f64,
    }
    impl OdeSystem<1> for Prothero {
        fn rhs(&self, t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
            dy[0] = -self.lambda * (y[0] - t.cos()) - t.sin();
        }
        fn jacobian(&self, _t: f64, _y: &[f64; 1], j: &mut [[f64; 1]; 1]) {
            j[0][0] = -self.lambda;
        }
        fn time_derivative(&self, t: f64, _y: &[f64; 1], _f: &[f64; 1], d: &mut [f64; 1]) {
            d[0] = -self.lambda * t.sin() - t.cos();
        }
    }

    const METHODS: [&Tableau; 2] = [&RODAS4, &RODAS4P];

    #[test]
    fn van_der_pol_matches_the_reference_value() {
        for method in METHODS {
            let opts = SolverOptions { rtol: 1e-8, method, ..Default::default() };
            let mut end = [0.0; 2];
            solve(&VanDerPol { eps: 1e-6 }, 0.0, [2.0, -0.66], &[1e-8; 2], &[2.0], &opts, samples(|_, _, y| end = *y)).unwrap();
            assert!((end[0] - 1.706_167_732_170_469).abs() < 1e-6, "{}: {end:?}", method.name);
        }
    }

    /// Largest error of the samples between steps, with the step held at `h_max`.
    fn worst_dense_error(method: &'static Tableau, lambda: f64, h_max: f64, rtol: f64) -> (f64, SolverStats) {
        let times: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.00713).collect();
        let opts = SolverOptions { rtol, h_max, method, ..Default::default() };
        let mut worst: f64 = 0.0;
        let stats = solve(&Prothero { lambda }, 0.0, [1.0], &[rtol], &times, &opts, samples(|_, t, y: &[f64; 1]| {
            worst = worst.max((y[0] - t.cos()).abs());
        }))
        .unwrap();
        (worst, stats)
    }

    #[test]
    fn dense_output_tracks_the_exact_solution_between_steps() {
        for method in METHODS {
            let (worst, stats) = worst_dense_error(method, 1e6, 0.01, 1e-9);
            assert!(worst < 2e-8, "{}: worst {worst}", method.name);
            // Steps of 0.01 s over samples 7.13 ms apart: the steps must not follow the samples.
            assert!(stats.accepted_steps < 800, "{stats:?}");
        }
    }

    #[test]
    fn dense_output_order() {
        // Halving the step cuts the interpolant's error about 16 times on a
        // non-stiff problem (O(h^4)); on a stiff one RODAS4's drops to about 8
        // (order 3), RODAS4P's keeps 16.
        for (method, stiff) in [(&RODAS4, (6.0, 12.0)), (&RODAS4P, (12.0, 23.0))] {
            let ratio = worst_dense_error(method, 1.0, 0.4, 1.0).0 / worst_dense_error(method, 1.0, 0.2, 1.0).0;
            assert!(ratio > 11.0 && ratio < 23.0, "{} non-stiff ratio {ratio}", method.name);
            let ratio = worst_dense_error(method, 1e6, 0.4, 1.0).0 / worst_dense_error(method, 1e6, 0.2, 1.0).0;
            assert!(ratio > stiff.0 && ratio < stiff.1, "{} stiff ratio {ratio}", method.name);
        }
    }

    /// The end error of fixed steps `h` on the Prothero-Robinson problem.
    fn prothero_error(method: &'static Tableau, lambda: f64, h: f64) -> f64 {
        let opts = SolverOptions { rtol: 1.0, h_max: h, method, ..Default::default() };
        let mut end = 0.0;
        solve(&Prothero { lambda }, 0.0, [1.0], &[1.0], &[2.0], &opts, samples(|_, _, y| end = y[0])).unwrap();
        (end - 2f64.cos()).abs()
    }

    #[test]
    fn fourth_order_convergence() {
        // Halving the step (through h_max on a non-stiff problem) cuts the error by about 2^4.
        for method in METHODS {
            let ratio = prothero_error(method, 1.0, 0.1) / prothero_error(method, 1.0, 0.05);
            assert!(ratio > 12.0 && ratio < 27.0, "{}: ratio {ratio}", method.name);
        }
    }

    #[test]
    fn rodas4p_keeps_its_accuracy_where_the_problem_is_stiff() {
        // Steps of h lambda = 5 and 500, the regime of the unit's chamber and
        // floating-piston modes: RODAS4 loses orders there (errors of 3e-7
        // and 5e-8), RODAS4P (built against it) stays below 2e-9 and 1e-10.
        assert!(prothero_error(&RODAS4, 1e2, 0.05) > 1e-7);
        assert!(prothero_error(&RODAS4P, 1e2, 0.05) < 2e-9);
        assert!(prothero_error(&RODAS4, 1e4, 0.05) > 1e-8);
        assert!(prothero_error(&RODAS4P, 1e4, 0.05) < 1e-10);
    }

    #[test]
    fn a_second_rejection_shrinks_by_the_order_the_error_showed() {
        // An error that fell as h^5 between two tries: the usual h^4 rule holds.
        assert_eq!(shrink_from_observed_order(Some((2e-3, 32.0 * 3.0)), 1e-3, 3.0), 1.0);
        // One that did not move: the largest shrink; one that halved with h: err^(1/1).
        assert_eq!(shrink_from_observed_order(Some((2e-3, 3.0)), 1e-3, 3.0), MAX_SHRINK);
        let fac = shrink_from_observed_order(Some((2e-3, 3.0)), 1e-3, 1.5);
        assert!((fac - 1.5 / SAFETY).abs() < 1e-12, "{fac}");
        assert_eq!(shrink_from_observed_order(None, 1e-3, 3.0), 1.0);
    }

    #[test]
    fn the_step_budget_ends_a_solve_with_a_clear_failure() {
        let opts = SolverOptions { rtol: 1e-10, step_budget: 10, ..Default::default() };
        let err = solve(&VanDerPol { eps: 1e-6 }, 0.0, [2.0, -0.66], &[1e-10; 2], &[2.0], &opts, samples(|_, _, _| {}))
            .unwrap_err();
        assert!(err.reason.contains("step budget"), "{err}");
        assert!(err.state.iter().all(|v| v.is_finite()));
    }
}
