//! A fully implicit integrator for any [`Rosenbrock`] system: an ESDIRK
//! (explicit first stage, singly diagonally implicit Runge-Kutta) method,
//! stiffly accurate and L-stable, with an embedded error estimate. Each
//! implicit stage
//!
//! `Y_i = y + h sum_{j<i} a_ij F_j + h gamma f(t + c_i h, Y_i)`
//!
//! is solved by simplified Newton iterations on the one matrix `I - h gamma J`
//! of the step (the system's own `factor(jac, 1/(h gamma))`), `J` taken at the
//! step's start and kept over later steps while the iterations converge fast, and
//! taken again at a stage's iterate (the matrix factorised again) when that
//! stage's iterations stall. Each stage starts from `F_i` extrapolated linearly
//! in `c` from the two stages before.
//! Unlike a Rosenbrock step, which is linearly implicit (its stages use `J`
//! itself, so its accuracy rests on `J` holding over the step), `f` is met at
//! the stages' actual values, and `J` only sets how fast the iterations converge.
//! The stage derivatives are recovered from the stage equations,
//! `F_i = (Y_i - y - h sum_{j<i} a_ij F_j) / (h gamma)`, not evaluated again
//! (which would amplify the iterations' residual by the stiff modes). The
//! new state is the last stage's value (stiffly accurate); the error estimate
//! is `h sum (b_j - bhat_j) F_j`, optionally filtered through
//! `(I - h gamma J)^-1` as Hairer and Wanner do for Radau IIA. Samples come from
//! an order-3 continuous extension `y0 + h sum b*_j(theta) F_j` (cubic weights
//! derived for this code: [`Esdirk::dense`]; the cubic Hermite interpolant of the
//! step's ends, tried first, made samples on rides ten times less accurate).
//!
//! Newton's convergence control and the Jacobian's reuse follow Hairer and
//! Wanner, "Solving Ordinary Differential Equations II", 2nd ed., 1996, section
//! IV.8: the rate `theta_k = |dY_k| / |dY_{k-1}|`, the iterations stopped when
//! `theta / (1 - theta) |dY|` is below `kappa` of the tolerance, abandoned (the
//! step cut by what the rate predicts, the Jacobian refreshed) when `theta >= 1`
//! or when the rate cannot converge within the iterations left.
//!
//! The method: ESDIRK4(3)6L[2]SA, the implicit part of Kennedy and Carpenter's
//! ARK4(3)6L[2]SA (C. A. Kennedy and M. H. Carpenter, "Additive Runge-Kutta
//! schemes for convection-diffusion-reaction equations", Applied Numerical
//! Mathematics 44 (2003) 139-181, table of ARK4(3)6L[2]SA): six stages, five
//! of them implicit, `gamma = 1/4`, order 4 with an embedded order 3, stage order 2; and
//! ESDIRK3(2)4L[2]SA, the implicit part of their ARK3(2)4L[2]SA (four stages, order 3(2)).
//!
//! Measured on rides (docs/vehicle.md section 8.1, `benchmarks/ride_methods.py`): slower than
//! RODAS4 at equal error, 1.6 to 2.0 times its CPU time on `bmr-quarter` and 2.1 to 2.7 times on
//! `bmr-pitch` at the rides' default error: fewer steps, but 12 to 17 iterations a step, and
//! the stiffness that runs away within a step still cuts the steps, now by stalling the
//! iterations. An experiment: rides reach it through `RideOptions::implicit`, no run names it.

use super::rodas::{error_norm, failure, initial_step, next_step, Controller, Fixed, FixedWatch, Frame, Rosenbrock, Watch};
use super::{Observer, OdeSystem, SolverFailure, SolverOptions, SolverStats};

/// Most stages a tableau may have.
pub const MAX_STAGES: usize = 6;

/// The coefficients of a stiffly accurate ESDIRK method: `a` lower triangular
/// with `a_11 = 0`, `a_ii = gamma` after it, the weights `b` its last row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Esdirk {
    pub name: &'static str,
    pub stages: usize,
    pub gamma: f64,
    pub c: [f64; MAX_STAGES],
    /// `a[i][j]`, `j <= i`, row `i` for stage `i` (0-based; row 0 is zeros).
    pub a: [[f64; MAX_STAGES]; MAX_STAGES],
    /// The embedded method's weights.
    pub b_hat: [f64; MAX_STAGES],
    /// The dense output's weights `b*_j(theta) = sum_k dense[k][j] theta^(k+1)` (cubic, `b*(1) = b`).
    pub dense: [[f64; MAX_STAGES]; 3],
    /// The embedded method's order `q`: the step-size controller's exponent is `1/(q + 1)`.
    pub embedded_order: i32,
}

/// ESDIRK4(3)6L\[2\]SA (Kennedy and Carpenter, 2003): the implicit tableau of ARK4(3)6L\[2\]SA.
pub const ESDIRK4: Esdirk = Esdirk {
    name: "ESDIRK4",
    embedded_order: 3,
    stages: 6,
    gamma: 0.25,
    c: [0.0, 0.5, 83.0 / 250.0, 31.0 / 50.0, 17.0 / 20.0, 1.0],
    a: [
        [0.0; 6],
        [0.25, 0.25, 0.0, 0.0, 0.0, 0.0],
        [8611.0 / 62500.0, -1743.0 / 31250.0, 0.25, 0.0, 0.0, 0.0],
        [5012029.0 / 34652500.0, -654441.0 / 2922500.0, 174375.0 / 388108.0, 0.25, 0.0, 0.0],
        [15267082809.0 / 155376265600.0, -71443401.0 / 120774400.0, 730878875.0 / 902184768.0, 2285395.0 / 8070912.0, 0.25, 0.0],
        [82889.0 / 524892.0, 0.0, 15625.0 / 83664.0, 69875.0 / 102672.0, -2260.0 / 8211.0, 0.25],
    ],
    b_hat: [4586570599.0 / 29645900160.0, 0.0, 178811875.0 / 945068544.0, 814220225.0 / 1159782912.0, -3700637.0 / 11593932.0, 61727.0 / 225920.0],
    // Derived for this code (not Kennedy and Carpenter's): the cubic weights of least norm that
    // meet the order-3 conditions at every theta (sum b* = theta, sum b* c = theta^2/2,
    // sum b* c^2 = theta^3/3; the stage order 2 makes the fourth, sum b* A c = theta^3/6, the
    // third's half) and give b at theta = 1; the tests check them.
    dense: [
        [0.9435358619438704, -0.02804707337482118, 0.17845550662359572, -0.10122577843957878, -0.06836538582654517, 0.07564686907347905],
        [-1.5092213742021874, 0.7902751755466377, 0.43662158309385163, 0.7832776393905126, 0.16516710635853937, -0.6661201301873538],
        [0.7236018074199884, -0.7622281021718165, -0.4283181491934466, -0.0014865656415992492, -0.3720422515270009, 0.8404732611138748],
    ],
};

/// `gamma` of ESDIRK3(2)4L[2]SA, a root of its L-stability polynomial as Kennedy and Carpenter give it.
const G3: f64 = 1767732205903.0 / 4055673282236.0;

/// ESDIRK3(2)4L\[2\]SA (Kennedy and Carpenter, 2003): the implicit tableau of ARK3(2)4L\[2\]SA;
/// four stages, three implicit, order 3 with an embedded order 2, stage order 2.
pub const ESDIRK3: Esdirk = Esdirk {
    name: "ESDIRK3",
    embedded_order: 2,
    stages: 4,
    gamma: G3,
    c: [0.0, 1767732205903.0 / 2027836641118.0, 0.6, 1.0, 0.0, 0.0],
    a: [
        [0.0; 6],
        [G3, G3, 0.0, 0.0, 0.0, 0.0],
        [2746238789719.0 / 10658868560708.0, -640167445237.0 / 6845629431997.0, G3, 0.0, 0.0, 0.0],
        [1471266399579.0 / 7840856788654.0, -4482444167858.0 / 7529755066697.0, 11266239266428.0 / 11593286722821.0, G3, 0.0, 0.0],
        [0.0; 6],
        [0.0; 6],
    ],
    b_hat: [2756255671327.0 / 12835298489170.0, -10771552573575.0 / 22201958757719.0, 9247589265047.0 / 10645013368117.0, 2193209047091.0 / 5459859503100.0, 0.0, 0.0],
    // Derived for this code as ESDIRK4's.
    dense: [
        [0.9978521682612221, -0.036973814856448024, 0.017225876146175847, 0.02189577044905006, 0.0, 0.0],
        [-1.3110041435472173, 0.3843854777544664, 1.9042504700179095, -0.9776318042251585, 0.0, 0.0],
        [0.5007929996327191, -0.9427091364749733, -0.9496864184423132, 1.3916025552845674, 0.0, 0.0],
    ],
};

/// How the stage equations are iterated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Newton {
    /// Most iterations a stage.
    pub max_iterations: usize,
    /// The iterations stop when their predicted remaining error is below `kappa` of the tolerance.
    pub kappa: f64,
    /// The Jacobian is kept for the next step while the step's worst rate stays below this.
    pub reuse_below: f64,
    /// Whether the error estimate is filtered through `(I - h gamma J)^-1`.
    pub filter_error: bool,
    /// The least rate a stage's first iteration assumes (the rate carried from the stage
    /// before, if larger): a first iterate is accepted only when `rate^0.8 |dY|` is below `kappa`.
    pub min_rate: f64,
    /// How many times a step may take a new Jacobian at a stage's current iterate, and
    /// factorise again, when that stage's iterations diverge or converge too slowly (0: the
    /// step is retried smaller at once, as Hairer's codes do).
    pub refresh: usize,
}

impl Default for Newton {
    fn default() -> Self {
        Newton { max_iterations: 7, kappa: 0.05, reuse_below: 0.05, filter_error: true, min_rate: 0.5, refresh: 6 }
    }
}

/// The vectors of a step, kept from step to step.
struct Work<V> {
    f: [V; MAX_STAGES],
    ystar: V,
    yi: V,
    fi: V,
    dy: V,
    scale: V,
    y_new: V,
    f_new: V,
    err: V,
    ys: V,
}

/// Why a step's iterations stopped short.
enum StepFailure {
    /// They diverged or converge too slowly: retry with `h` times this.
    Newton(f64),
    /// A stage went non-finite or the matrix was singular.
    Broken(String),
}

/// Integrates any [`Rosenbrock`] system with `method` as [`super::integrate`] does with a
/// Rosenbrock tableau (`opts.method` is not read): the same samples, observer calls, budget,
/// step limit and failures. `stats.newton_iterations` counts the stage iterations (each one
/// right-hand side and one solve), `stats.newton_failures` the steps retried because they did not converge.
#[allow(clippy::too_many_arguments)]
pub fn integrate_esdirk<S: Rosenbrock>(
    sys: &S,
    t0: f64,
    y0: S::State,
    atol: &[f64],
    sample_times: &[f64],
    opts: &SolverOptions,
    method: &Esdirk,
    newton: &Newton,
    mut observer: impl Watch<S::State>,
) -> Result<SolverStats, SolverFailure> {
    let mut stats = SolverStats::default();
    let Some((mut frame, rtol)) = Frame::begin(sys, t0, &y0, sample_times, opts, &mut observer)? else { return Ok(stats) };
    let (t_end, span) = (frame.t_end, frame.span);
    let mut t = t0;
    let mut y = y0;
    let mut w = Work {
        f: std::array::from_fn(|_| sys.zeros()),
        ystar: sys.zeros(),
        yi: sys.zeros(),
        fi: sys.zeros(),
        dy: sys.zeros(),
        scale: sys.zeros(),
        y_new: sys.zeros(),
        f_new: sys.zeros(),
        err: sys.zeros(),
        ys: sys.zeros(),
    };
    sys.rhs(t, &y, &mut w.f[0]);
    stats.rhs_evals += 1;
    let guess = if opts.first_step > 0.0 { opts.first_step } else { initial_step(y.as_ref(), w.f[0].as_ref(), atol, rtol.as_ref()) };
    let mut h = guess.min(opts.h_max).min(span);
    let mut last_domain_error: Option<String> = None;
    let mut rejected_last = false;
    let mut control = Controller::new(method.embedded_order);
    let mut jac = sys.new_jacobian();
    let mut lu = sys.new_factor();
    // The Jacobian is at the current (t, y) (`jac_current`), or an earlier point's kept while
    // the iterations converged fast; the factor holds `I/(h gamma) - J` for `lu_h` (0: none).
    let mut have_jac = false;
    let mut jac_current = false;
    let mut lu_h = 0.0;
    let mut eta_old: f64 = 1.0;

    while t < t_end {
        let (last, wanted) = frame.step_from(sys, t, &y, &mut h, &stats, opts, &mut last_domain_error)?;
        if !have_jac {
            sys.jacobian(t, &y, &mut jac);
            stats.jacobian_evals += 1;
            have_jac = true;
            jac_current = true;
            lu_h = 0.0;
        }
        let outcome = if lu_h != h && !sys.factor(&jac, 1.0 / (h * method.gamma), &mut lu) {
            lu_h = 0.0;
            Err(StepFailure::Broken("singular stage matrix".into()))
        } else {
            if lu_h != h {
                stats.decompositions += 1;
                lu_h = h;
            }
            for (s, (yv, (a, r))) in w.scale.as_mut().iter_mut().zip(y.as_ref().iter().zip(atol.iter().zip(rtol.as_ref()))) {
                *s = 1.0 / (a + r * yv.abs());
            }
            let mut refreshes = 0;
            let r = esdirk_step(sys, t, &y, h, method, newton, &mut jac, &mut lu, &mut refreshes, &mut eta_old, &mut stats, &mut w);
            if refreshes > 0 {
                // The Jacobian is now a stage's, the factor this h's.
                jac_current = false;
                have_jac = r.is_ok();
            }
            r
        };
        let err = match outcome {
            Ok(theta) => {
                if let Some(reason) = sys.domain_error(t + h, &w.y_new) {
                    last_domain_error = Some(reason);
                    f64::INFINITY
                } else {
                    if newton.filter_error {
                        let d = 1.0 / (h * method.gamma);
                        for v in w.err.as_mut() {
                            *v *= d;
                        }
                        sys.solve_factored(&lu, &mut w.err);
                        stats.linear_solves += 1;
                    }
                    // Keep the Jacobian for the next step only while it served well.
                    if theta > newton.reuse_below {
                        have_jac = false;
                    }
                    error_norm(y.as_ref(), w.y_new.as_ref(), w.err.as_ref(), atol, rtol.as_ref())
                }
            }
            Err(StepFailure::Newton(cut)) => {
                stats.newton_failures += 1;
                stats.rejected_steps += 1;
                rejected_last = true;
                if !jac_current {
                    have_jac = false;
                }
                h *= cut;
                continue;
            }
            Err(StepFailure::Broken(reason)) => {
                last_domain_error = Some(reason);
                f64::INFINITY
            }
        };
        if !err.is_finite() {
            stats.rejected_steps += 1;
            rejected_last = true;
            if !jac_current {
                have_jac = false;
            }
            h *= 0.25;
            continue;
        }
        if err <= 1.0 {
            let fac = control.accept(h, err);
            let t_new = if last { t_end } else { t + h };
            sys.project(t_new, &mut w.y_new);
            sys.rhs(t_new, &w.y_new, &mut w.f_new);
            stats.rhs_evals += 1;
            let Work { f, ys, .. } = &mut w;
            frame.samples_to(sys, sample_times, t, h, t_new, ys, &mut observer, |theta, out| dense_at(method, &y, f, h, theta, out));
            t = t_new;
            std::mem::swap(&mut y, &mut w.y_new);
            std::mem::swap(&mut w.f[0], &mut w.f_new);
            jac_current = false;
            observer.step(t, &y);
            stats.accepted_steps += 1;
            if let Some(reason) = observer.halt() {
                return Err(failure(t, &y, reason));
            }
            (h, stats.next_step) = next_step(h, fac, opts.h_max, rejected_last, last, wanted);
            rejected_last = false;
            last_domain_error = None;
        } else {
            stats.rejected_steps += 1;
            h = control.reject(h, err, stats.accepted_steps == 0 && !rejected_last);
            rejected_last = true;
            // A rejected step retries with the Jacobian of its own start.
            if !jac_current {
                have_jac = false;
            }
        }
    }
    frame.finish(sample_times, &y, &mut observer);
    Ok(stats)
}

/// Weighted r.m.s. of `v` with the reciprocal scales `inv_scale`.
#[inline(always)]
fn weighted_rms(v: &[f64], inv_scale: &[f64]) -> f64 {
    let n = v.len();
    let inv_scale = &inv_scale[..n];
    let sum: f64 = (0..n).map(|i| (v[i] * inv_scale[i]).powi(2)).sum();
    (sum / n as f64).sqrt()
}

/// One step of size `h` from `(t, y)` with `w.f[0] = f(t, y)`: the new state into `w.y_new`,
/// the error estimate into `w.err`. Returns the worst convergence rate of its iterations.
#[allow(clippy::too_many_arguments)]
fn esdirk_step<S: Rosenbrock>(
    sys: &S,
    t: f64,
    y: &S::State,
    h: f64,
    tab: &Esdirk,
    newton: &Newton,
    jac: &mut S::Jacobian,
    lu: &mut S::Factor,
    refreshes: &mut usize,
    eta_old: &mut f64,
    stats: &mut SolverStats,
    w: &mut Work<S::State>,
) -> Result<f64, StepFailure> {
    let hg = h * tab.gamma;
    let inv_hg = 1.0 / hg;
    let mut worst_theta: f64 = 0.0;
    let n = y.as_ref().len();
    for i in 1..tab.stages {
        // ystar = y + h sum_{j<i} a_ij F_j; the predictor Y = ystar + h gamma F_i with F_i
        // extrapolated linearly in c from the two stages before (the first implicit ones: F_{i-1}).
        {
            let (done, _) = w.f.split_at(i);
            let ys = w.ystar.as_mut();
            ys.copy_from_slice(y.as_ref());
            for (j, fj) in done.iter().enumerate() {
                let c = h * tab.a[i][j];
                if c != 0.0 {
                    for (v, f) in ys.iter_mut().zip(fj.as_ref()) {
                        *v += c * f;
                    }
                }
            }
            let yi = w.yi.as_mut();
            if i >= 3 {
                let r = (tab.c[i] - tab.c[i - 1]) / (tab.c[i - 1] - tab.c[i - 2]);
                for (((v, s), f), g) in yi.iter_mut().zip(w.ystar.as_ref()).zip(done[i - 1].as_ref()).zip(done[i - 2].as_ref()) {
                    *v = s + hg * (f + r * (f - g));
                }
            } else {
                for ((v, s), f) in yi.iter_mut().zip(w.ystar.as_ref()).zip(done[i - 1].as_ref()) {
                    *v = s + hg * f;
                }
            }
        }
        let ti = t + tab.c[i] * h;
        let mut eta0 = eta_old.max(newton.min_rate);
        let eta = loop {
            match iterate_stage(sys, ti, inv_hg, newton, lu, eta0, &mut worst_theta, stats, w)? {
                Ok(eta) => break eta,
                Err(cut) => {
                    if *refreshes >= newton.refresh {
                        return Err(StepFailure::Newton(cut));
                    }
                    // A Jacobian at this stage's iterate, and the matrix again, for the rest of the step.
                    *refreshes += 1;
                    sys.jacobian(ti, &w.yi, jac);
                    stats.jacobian_evals += 1;
                    if !sys.factor(jac, inv_hg, lu) {
                        return Err(StepFailure::Broken("singular stage matrix".into()));
                    }
                    stats.decompositions += 1;
                    eta0 = 1.0;
                }
            }
        };
        *eta_old = eta;
        // F_i from the stage equation.
        {
            let (fi, ys, yi) = (w.f[i].as_mut(), w.ystar.as_ref(), w.yi.as_ref());
            for m in 0..n {
                fi[m] = (yi[m] - ys[m]) * inv_hg;
            }
        }
    }
    if w.yi.as_ref().iter().any(|v| !v.is_finite()) {
        return Err(StepFailure::Broken("non-finite state in a stage".into()));
    }
    // Stiffly accurate: the last stage is the new state.
    w.y_new.as_mut().copy_from_slice(w.yi.as_ref());
    let s = tab.stages;
    let e = w.err.as_mut();
    e.fill(0.0);
    for j in 0..s {
        let c = h * (tab.a[s - 1][j] - tab.b_hat[j]);
        if c != 0.0 {
            for (v, f) in e.iter_mut().zip(w.f[j].as_ref()) {
                *v += c * f;
            }
        }
    }
    Ok(worst_theta)
}

/// Simplified Newton iterations on stage equation `Y = ystar + h gamma f(ti, Y)` from the
/// predictor in `w.yi` (left there: converged, the rate `eta`; not, the step's cut and `w.yi`
/// the last iterate).
#[allow(clippy::too_many_arguments)]
fn iterate_stage<S: Rosenbrock>(
    sys: &S,
    ti: f64,
    inv_hg: f64,
    newton: &Newton,
    lu: &S::Factor,
    eta0: f64,
    worst_theta: &mut f64,
    stats: &mut SolverStats,
    w: &mut Work<S::State>,
) -> Result<Result<f64, f64>, StepFailure> {
    let n = w.yi.as_ref().len();
    let mut dn_prev = 0.0;
    let mut eta = eta0.max(f64::EPSILON).powf(0.8);
    for k in 0..newton.max_iterations {
        sys.rhs(ti, &w.yi, &mut w.fi);
        stats.rhs_evals += 1;
        stats.newton_iterations += 1;
        // dY = (I - h gamma J)^-1 (ystar + h gamma f(Y) - Y) = (I/(h gamma) - J)^-1 ((ystar - Y)/(h gamma) + f(Y)).
        {
            let (d, ys, yi, fi) = (w.dy.as_mut(), w.ystar.as_ref(), w.yi.as_ref(), w.fi.as_ref());
            for m in 0..n {
                d[m] = (ys[m] - yi[m]) * inv_hg + fi[m];
            }
        }
        sys.solve_factored(lu, &mut w.dy);
        stats.linear_solves += 1;
        let dn = weighted_rms(w.dy.as_ref(), w.scale.as_ref());
        if !dn.is_finite() {
            return Err(StepFailure::Broken("non-finite state in a stage".into()));
        }
        if k > 0 {
            let theta = dn / dn_prev;
            *worst_theta = worst_theta.max(theta);
            if theta >= 0.99 {
                return Ok(Err(0.5));
            }
            // Would the rate reach the tolerance within the iterations left?
            let left = (newton.max_iterations - 1 - k) as i32;
            let predicted = theta.powi(left) / (1.0 - theta) * dn / newton.kappa;
            if predicted >= 1.0 {
                let q = predicted.clamp(1e-4, 20.0);
                return Ok(Err((0.8 * q.powf(-1.0 / (4.0 + left as f64))).min(0.5)));
            }
            eta = theta / (1.0 - theta);
        }
        for (v, d) in w.yi.as_mut().iter_mut().zip(w.dy.as_ref()) {
            *v += d;
        }
        dn_prev = dn;
        if eta * dn <= newton.kappa || dn == 0.0 {
            return Ok(Ok(eta));
        }
    }
    Ok(Err(0.5))
}

/// The continuous extension at `theta` of a step of size `h` from `y0` with stage derivatives
/// `f`: `y0 + h sum_j b*_j(theta) F_j`, `b*_j(theta) = sum_k dense[k][j] theta^(k+1)`.
fn dense_at<V: AsRef<[f64]> + AsMut<[f64]>>(tab: &Esdirk, y0: &V, f: &[V; MAX_STAGES], h: f64, theta: f64, out: &mut V) {
    let o = out.as_mut();
    o.copy_from_slice(y0.as_ref());
    for (j, fj) in f.iter().enumerate().take(tab.stages) {
        let d = &tab.dense;
        let bj = h * theta * (d[0][j] + theta * (d[1][j] + theta * d[2][j]));
        if bj != 0.0 {
            for (v, fv) in o.iter_mut().zip(fj.as_ref()) {
                *v += bj * fv;
            }
        }
    }
}

/// Integrates `sys`, a system of `N` states with a dense Jacobian, as [`integrate_esdirk`] does any [`Rosenbrock`] system.
#[allow(clippy::too_many_arguments)]
pub fn solve_esdirk<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t0: f64,
    y0: [f64; N],
    atol: &[f64; N],
    sample_times: &[f64],
    opts: &SolverOptions,
    method: &Esdirk,
    newton: &Newton,
    observer: impl Observer<N>,
) -> Result<SolverStats, SolverFailure> {
    integrate_esdirk(&Fixed::<S, N>(sys), t0, y0, atol, sample_times, opts, method, newton, FixedWatch(observer))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::rodas::tests::{Prothero, VanDerPol};
    use crate::solver::samples;

    #[test]
    fn the_tableau_meets_the_order_conditions() {
        // Order 4 (3) for b (the last row), 3 (2) for b_hat: the eight (four, two) rooted-tree
        // conditions, an independent check of the transcribed fractions; rows sum to c.
        for (t, order) in [(&ESDIRK4, 4), (&ESDIRK3, 3)] {
        let conditions_of = |p: usize| [1, 2, 4, 8][p - 1];
        let s = t.stages;
        let a = |i: usize, j: usize| t.a[i][j];
        let c = &t.c;
        for i in 0..s {
            let row: f64 = (0..s).map(|j| a(i, j)).sum();
            assert!((row - c[i]).abs() < 1e-14, "row {i}");
            if i > 0 {
                assert_eq!(a(i, i), t.gamma);
            }
        }
        let ac: Vec<f64> = (0..s).map(|i| (0..s).map(|j| a(i, j) * c[j]).sum()).collect();
        let ac2: Vec<f64> = (0..s).map(|i| (0..s).map(|j| a(i, j) * c[j] * c[j]).sum()).collect();
        let aac: Vec<f64> = (0..s).map(|i| (0..s).map(|j| a(i, j) * ac[j]).sum()).collect();
        let conditions = |b: &[f64]| {
            let sum = |g: &dyn Fn(usize) -> f64| (0..s).map(|i| b[i] * g(i)).sum::<f64>();
            [
                sum(&|_| 1.0) - 1.0,
                sum(&|i| c[i]) - 0.5,
                sum(&|i| c[i] * c[i]) - 1.0 / 3.0,
                sum(&|i| ac[i]) - 1.0 / 6.0,
                sum(&|i| c[i].powi(3)) - 0.25,
                sum(&|i| c[i] * ac[i]) - 0.125,
                sum(&|i| ac2[i]) - 1.0 / 12.0,
                sum(&|i| aac[i]) - 1.0 / 24.0,
            ]
        };
        let b: Vec<f64> = (0..s).map(|j| a(s - 1, j)).collect();
        for (k, r) in conditions(&b).iter().take(conditions_of(order)).enumerate() {
            assert!(r.abs() < 1e-13, "{}: b, condition {k}: {r}", t.name);
        }
        assert!(conditions(&b)[conditions_of(order)..].iter().any(|r| r.abs() > 1e-4) || order == 4);
        let q = t.embedded_order as usize;
        assert_eq!(q, order - 1);
        for (k, r) in conditions(&t.b_hat).iter().take(conditions_of(q)).enumerate() {
            assert!(r.abs() < 1e-13, "{}: b_hat, condition {k}: {r}", t.name);
        }
        // The embedded method is of its order exactly (else its estimate would vanish on the next order's terms).
        assert!(conditions(&t.b_hat)[conditions_of(q)..conditions_of(q + 1)].iter().any(|r| r.abs() > 1e-4));
        // The dense output: order 3 at every theta (the conditions scaled by theta^order), b at 1.
        for theta in [0.0, 0.1, 0.37, 0.5, 0.8, 1.0] {
            let bs: Vec<f64> = (0..s).map(|j| theta * (t.dense[0][j] + theta * (t.dense[1][j] + theta * t.dense[2][j]))).collect();
            let sum = |g: &dyn Fn(usize) -> f64| (0..s).map(|i| bs[i] * g(i)).sum::<f64>();
            let r = [
                sum(&|_| 1.0) - theta,
                sum(&|i| c[i]) - theta * theta / 2.0,
                sum(&|i| c[i] * c[i]) - theta.powi(3) / 3.0,
                sum(&|i| ac[i]) - theta.powi(3) / 6.0,
            ];
            assert!(r.iter().all(|v| v.abs() < 1e-14), "{}: theta {theta}: {r:?}", t.name);
            if theta == 1.0 {
                assert!(bs.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-14));
            }
        }
        }
    }

    /// `y' = lambda y`: one step of `h lambda = z` from 1 (the stability function's value).
    fn one_step(method: &Esdirk, z: f64) -> f64 {
        struct Linear(f64);
        impl OdeSystem<1> for Linear {
            fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
                dy[0] = self.0 * y[0];
            }
            fn jacobian(&self, _t: f64, _y: &[f64; 1], j: &mut [[f64; 1]; 1]) {
                j[0][0] = self.0;
            }
            fn time_derivative(&self, _t: f64, _y: &[f64; 1], _f: &[f64; 1], d: &mut [f64; 1]) {
                d[0] = 0.0;
            }
        }
        let opts = SolverOptions { rtol: 1e3, h_max: 1.0, first_step: 1.0, ..Default::default() };
        let mut end = 0.0;
        solve_esdirk(&Linear(z), 0.0, [1.0], &[1e3], &[1.0], &opts, method, &Newton::default(), samples(|_, _, y| end = y[0])).unwrap();
        end
    }

    #[test]
    fn it_is_l_stable() {
        // R(z) -> 0 as z -> -infinity (L-stable), |R| < 1 along the negative axis, and R(-0.1)
        // within the method's order of exp(-0.1).
        for (m, close) in [(&ESDIRK4, 1e-6), (&ESDIRK3, 1e-5)] {
            assert!(one_step(m, -1e8).abs() < 1e-6, "{}: {}", m.name, one_step(m, -1e8));
            assert!(one_step(m, -1e8).abs() < 1e-3 * one_step(m, -1e4).abs());
            for z in [-0.5, -2.0, -10.0, -100.0, -1e4] {
                assert!(one_step(m, z).abs() < 1.0, "{}: R({z}) = {}", m.name, one_step(m, z));
            }
            assert!((one_step(m, -0.1) - (-0.1f64).exp()).abs() < close, "{}", m.name);
        }
    }

    #[test]
    fn van_der_pol_matches_the_reference_value() {
        for m in [&ESDIRK4, &ESDIRK3] {
            let opts = SolverOptions { rtol: 1e-8, ..Default::default() };
            let mut end = [0.0; 2];
            let stats = solve_esdirk(&VanDerPol { eps: 1e-6 }, 0.0, [2.0, -0.66], &[1e-8; 2], &[2.0], &opts, m, &Newton::default(), samples(|_, _, y| end = *y)).unwrap();
            assert!((end[0] - 1.706_167_732_170_469).abs() < 1e-6, "{}: {end:?}", m.name);
            // Newton's iterations ran (one at least a stage), and the Jacobian was kept over steps where they converged fast.
            assert!(stats.newton_iterations >= (m.stages - 1) * stats.accepted_steps, "{stats:?}");
            assert!(stats.jacobian_evals < stats.accepted_steps, "{stats:?}");
        }
    }

    /// The end error of fixed steps `h` on the Prothero-Robinson problem.
    fn prothero_error(method: &Esdirk, lambda: f64, h: f64) -> f64 {
        let opts = SolverOptions { rtol: 1.0, h_max: h, first_step: h, ..Default::default() };
        let mut end = 0.0;
        solve_esdirk(&Prothero { lambda }, 0.0, [1.0], &[1.0], &[2.0], &opts, method, &Newton::default(), samples(|_, _, y| end = y[0])).unwrap();
        (end - 2f64.cos()).abs()
    }

    #[test]
    fn fourth_and_third_order_convergence() {
        // Halving the step on a non-stiff problem cuts the error by about 2^4 (ESDIRK4), 2^3 (ESDIRK3).
        let ratio = prothero_error(&ESDIRK4, 1.0, 0.1) / prothero_error(&ESDIRK4, 1.0, 0.05);
        assert!(ratio > 12.0 && ratio < 27.0, "ratio {ratio}");
        let ratio = prothero_error(&ESDIRK3, 1.0, 0.1) / prothero_error(&ESDIRK3, 1.0, 0.05);
        assert!(ratio > 6.0 && ratio < 12.0, "ratio {ratio}");
    }

    #[test]
    fn stiff_prothero_robinson_keeps_the_stage_order() {
        // Where h lambda is large the error falls with the stage order, 2, not 4 (order
        // reduction: Hairer and Wanner II, section IV.15), and stays small.
        for m in [&ESDIRK4, &ESDIRK3] {
            for lambda in [1e4, 1e6] {
                let (e1, e2) = (prothero_error(m, lambda, 0.1), prothero_error(m, lambda, 0.05));
                assert!(e1 < 1e-6, "{} lambda {lambda}: {e1}", m.name);
                let ratio = e1 / e2;
                assert!(ratio > 3.0, "{} lambda {lambda}: ratio {ratio}", m.name);
            }
        }
    }

    /// `y = (u + v, u - v)` with `u = exp(-t)`, `v = exp(-1e4 t)`: a linear system with a stiff mode.
    struct TwoModes;
    impl OdeSystem<2> for TwoModes {
        fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
            let (u, v) = (0.5 * (y[0] + y[1]), 0.5 * (y[0] - y[1]));
            let (du, dv) = (-u, -1e4 * v);
            *dy = [du + dv, du - dv];
        }
        fn jacobian(&self, _t: f64, _y: &[f64; 2], j: &mut [[f64; 2]; 2]) {
            let (a, b) = (0.5 * (-1.0 - 1e4), 0.5 * (-1.0 + 1e4));
            *j = [[a, b], [b, a]];
        }
        fn time_derivative(&self, _t: f64, _y: &[f64; 2], _f: &[f64; 2], d: &mut [f64; 2]) {
            *d = [0.0; 2];
        }
    }

    #[test]
    fn samples_follow_the_closed_form() {
        let times: Vec<f64> = (0..=400).map(|i| i as f64 * 0.005).collect();
        for rtol in [1e-6, 1e-9] {
            let opts = SolverOptions { rtol, ..Default::default() };
            let mut worst: f64 = 0.0;
            let stats = solve_esdirk(&TwoModes, 0.0, [2.0, 0.0], &[rtol; 2], &times, &opts, &ESDIRK4, &Newton::default(), samples(|_, t, y: &[f64; 2]| {
                let (u, v) = ((-t).exp(), (-1e4 * t).exp());
                worst = worst.max((y[0] - (u + v)).abs()).max((y[1] - (u - v)).abs());
            }))
            .unwrap();
            assert!(worst < 30.0 * rtol, "rtol {rtol}: worst {worst}, {stats:?}");
        }
    }

    #[test]
    fn dense_output_tracks_the_exact_solution_between_steps() {
        let times: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.00713).collect();
        let opts = SolverOptions { rtol: 1e-9, h_max: 0.01, ..Default::default() };
        let mut worst: f64 = 0.0;
        let stats = solve_esdirk(&Prothero { lambda: 1e6 }, 0.0, [1.0], &[1e-9], &times, &opts, &ESDIRK4, &Newton::default(), samples(|_, t, y: &[f64; 1]| {
            worst = worst.max((y[0] - t.cos()).abs());
        }))
        .unwrap();
        assert!(worst < 2e-8, "worst {worst}");
        assert!(stats.accepted_steps < 800, "{stats:?}");
    }

    #[test]
    fn the_step_budget_ends_a_solve_with_a_clear_failure() {
        let opts = SolverOptions { rtol: 1e-10, step_budget: 10, ..Default::default() };
        let err = solve_esdirk(&VanDerPol { eps: 1e-6 }, 0.0, [2.0, -0.66], &[1e-10; 2], &[2.0], &opts, &ESDIRK4, &Newton::default(), samples(|_, _, _| {}))
            .unwrap_err();
        assert!(err.reason.contains("step budget"), "{err}");
    }
}
