//! RODAS4: the 6-stage, order 4(3), L-stable and stiffly accurate Rosenbrock
//! method of Hairer and Wanner, "Solving Ordinary Differential Equations II"
//! (2nd ed., 1996), section IV.7, with its order-3 dense output. The
//! coefficients are the method's published values (the `RODAS` code's set 1).
//!
//! In the W-transformed form each stage solves
//! `(I/(h gamma) - J) k_i = f(t + c_i h, y + sum_j a_ij k_j) + sum_j (c_ij/h) k_j + h d_i f_t`,
//! the new state is `y + sum a_6j k_j + k_6` and `k_6` alone is the error estimate.

use super::{Lu, Observer, OdeSystem, SolverFailure, SolverOptions, SolverStats};

const GAMMA: f64 = 0.25;
const C2: f64 = 0.386;
const C3: f64 = 0.21;
const C4: f64 = 0.63;
const D1: f64 = 0.25;
const D2: f64 = -0.1043;
const D3: f64 = 0.1035;
const D4: f64 = -0.036_200_000_000_000_23;
const A21: f64 = 1.544;
const A31: f64 = 0.946_678_528_081_582_6;
const A32: f64 = 0.255_701_169_898_328_4;
const A41: f64 = 3.314_825_187_068_521;
const A42: f64 = 2.896_124_015_972_201;
const A43: f64 = 0.998_641_913_997_781_7;
const A51: f64 = 1.221_224_509_226_641;
const A52: f64 = 6.019_134_481_288_629;
const A53: f64 = 12.537_083_329_320_87;
const A54: f64 = -0.687_886_036_105_895;
const C21: f64 = -5.6688;
const C31: f64 = -2.430_093_356_833_875;
const C32: f64 = -0.206_359_915_709_191_5;
const C41: f64 = -0.107_352_905_815_137_5;
const C42: f64 = -9.594_562_251_023_355;
const C43: f64 = -20.470_286_148_096_16;
const C51: f64 = 7.496_443_313_967_647;
const C52: f64 = -10.246_804_314_643_52;
const C53: f64 = -33.999_903_528_199_05;
const C54: f64 = 11.708_908_932_061_6;
const C61: f64 = 8.083_246_795_921_522;
const C62: f64 = -7.981_132_988_064_893;
const C63: f64 = -31.521_594_328_743_71;
const C64: f64 = 16.319_305_431_231_36;
const C65: f64 = -6.058_818_238_834_054;
const DENSE2: [f64; 5] = [
    10.126_235_083_445_86,
    -7.487_995_877_610_167,
    -34.800_918_615_557_47,
    -7.992_771_707_568_823,
    1.025_137_723_295_662,
];
const DENSE3: [f64; 5] = [
    -0.676_280_339_280_125_3,
    6.087_714_651_680_015,
    16.430_843_208_924_78,
    24.767_225_114_183_86,
    -6.594_389_125_716_872,
];

/// Step-size controller bounds and safety factor (Hairer's defaults).
const SAFETY: f64 = 0.9;
const MAX_SHRINK: f64 = 5.0;
const MAX_GROW: f64 = 6.0;

/// Integrates `sys` from `(t0, y0)` through the increasing `sample_times`
/// (all `>= t0`) and hands `observer` the state at each one, in order, and
/// after each accepted step. Samples inside a step come from the method's dense output.
pub fn solve<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t0: f64,
    y0: [f64; N],
    atol: &[f64; N],
    sample_times: &[f64],
    opts: &SolverOptions,
    mut observer: impl Observer<N>,
) -> Result<SolverStats, SolverFailure> {
    let mut stats = SolverStats::default();
    let Some(&t_end) = sample_times.last() else { return Ok(stats) };
    let fail = |t: f64, y: &[f64; N], reason: String| SolverFailure { time: t, state: y.to_vec(), reason };
    if let Some(reason) = sys.domain_error(t0, &y0) {
        return Err(fail(t0, &y0, reason));
    }
    let weights = sys.relative_weights();
    let rtol: [f64; N] = std::array::from_fn(|i| opts.rtol * weights[i]);
    let mut t = t0;
    let mut y = y0;
    let mut next = 0;
    while next < sample_times.len() && sample_times[next] <= t0 {
        observer.sample(next, sample_times[next], &y);
        next += 1;
    }
    let span = t_end - t0;
    let h_min = 1e-14 * t_end.abs().max(1.0);
    let mut f0 = [0.0; N];
    sys.rhs(t, &y, &mut f0);
    stats.rhs_evals += 1;
    let mut h = initial_step(&y, &f0, atol, &rtol).min(opts.h_max).min(span);
    let mut last_domain_error: Option<String> = None;
    let mut rejected_last = false;
    let mut accepted_before: Option<(f64, f64)> = None; // (h, err) of the previous accepted step

    let mut jac = [[0.0; N]; N];
    let mut dfdt = [0.0; N];
    while t < t_end {
        if stats.accepted_steps + stats.rejected_steps >= opts.step_budget {
            return Err(fail(t, &y, format!("step budget of {} steps exhausted", opts.step_budget)));
        }
        if h < h_min {
            let why = last_domain_error.take().unwrap_or_else(|| "error test failed repeatedly".into());
            return Err(fail(t, &y, format!("step size fell below {h_min:.1e} s ({why})")));
        }
        let last = t + h >= t_end - 1e-12 * span;
        if last {
            h = t_end - t;
        }
        // A rejected step retries from the same (t, y): its Jacobian still holds.
        if !rejected_last {
            sys.jacobian(t, &y, &mut jac);
            sys.time_derivative(t, &y, &f0, &mut dfdt);
            stats.jacobian_evals += 1;
        }

        let trial = rodas_step(sys, t, &y, &f0, &jac, &dfdt, h, &mut stats);
        let (y_new, k, err) = match trial {
            Ok((y_new, k)) => {
                if let Some(reason) = sys.domain_error(t + h, &y_new) {
                    last_domain_error = Some(reason);
                    (y_new, k, f64::INFINITY)
                } else {
                    let err = error_norm(&y, &y_new, &k[5], atol, &rtol);
                    (y_new, k, err)
                }
            }
            Err(reason) => {
                last_domain_error = Some(reason);
                ([f64::NAN; N], [[0.0; N]; 6], f64::INFINITY)
            }
        };

        if !err.is_finite() {
            stats.rejected_steps += 1;
            rejected_last = true;
            h *= 0.25;
            continue;
        }
        let mut fac = (err.sqrt().sqrt() / SAFETY).clamp(1.0 / MAX_GROW, MAX_SHRINK);
        if err <= 1.0 {
            // Gustafsson's predictive controller damps step-size oscillation.
            if let Some((h_prev, err_prev)) = accepted_before {
                let gus = (h_prev / h) * (err * err / err_prev).sqrt().sqrt() / SAFETY;
                fac = fac.max(gus.clamp(1.0 / MAX_GROW, MAX_SHRINK));
            }
            accepted_before = Some((h, err.max(1e-2)));
            let t_new = if last { t_end } else { t + h };
            while next < sample_times.len() && sample_times[next] <= t_new {
                let theta = ((sample_times[next] - t) / h).clamp(0.0, 1.0);
                let ys = dense_output(&y, &y_new, &k, theta);
                observer.sample(next, sample_times[next], &ys);
                next += 1;
            }
            t = t_new;
            y = y_new;
            observer.step(t, &y);
            stats.accepted_steps += 1;
            sys.rhs(t, &y, &mut f0);
            stats.rhs_evals += 1;
            let mut h_new = (h / fac).min(opts.h_max);
            if rejected_last {
                h_new = h_new.min(h);
            }
            rejected_last = false;
            last_domain_error = None;
            h = h_new;
        } else {
            stats.rejected_steps += 1;
            h = if stats.accepted_steps == 0 && !rejected_last { h * 0.1 } else { h / fac };
            rejected_last = true;
        }
    }
    while next < sample_times.len() {
        observer.sample(next, sample_times[next], &y);
        next += 1;
    }
    Ok(stats)
}

/// One RODAS4 step of size `h`; the new state and the six stage vectors.
#[allow(clippy::too_many_arguments)]
fn rodas_step<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    jac: &[[f64; N]; N],
    dfdt: &[f64; N],
    h: f64,
    stats: &mut SolverStats,
) -> Result<([f64; N], [[f64; N]; 6]), String> {
    let mut m = [[0.0; N]; N];
    let diag = 1.0 / (h * GAMMA);
    for i in 0..N {
        for j in 0..N {
            m[i][j] = -jac[i][j];
        }
        m[i][i] += diag;
    }
    let lu = Lu::factor(m).ok_or_else(|| "singular stage matrix".to_string())?;
    stats.decompositions += 1;
    let inv_h = 1.0 / h;
    let mut k = [[0.0; N]; 6];
    let mut first = *f0;
    for n in 0..N {
        first[n] += h * D1 * dfdt[n];
    }
    lu.solve(&mut first);
    k[0] = first;
    let mut st = Stage { sys, lu: &lu, t, h, inv_h, y, dfdt, stats };
    st.run(&mut k, 1, [A21], [C21], C2, D2);
    st.run(&mut k, 2, [A31, A32], [C31, C32], C3, D3);
    st.run(&mut k, 3, [A41, A42, A43], [C41, C42, C43], C4, D4);
    st.run(&mut k, 4, [A51, A52, A53, A54], [C51, C52, C53, C54], 1.0, 0.0);
    // Stiffly accurate: stage 6's point is the embedded solution y + sum a_5j k_j + k_5.
    let a6 = [A51, A52, A53, A54, 1.0];
    st.run(&mut k, 5, a6, [C61, C62, C63, C64, C65], 1.0, 0.0);
    st.stats.linear_solves += 6;
    let mut y_new = combine(y, a6, &k);
    for n in 0..N {
        y_new[n] += k[5][n];
    }
    if y_new.iter().any(|v| !v.is_finite()) {
        return Err("non-finite state in a stage".into());
    }
    Ok((y_new, k))
}

/// `base + sum_j coefs[j] k_j`, with the width `M` known to the compiler.
#[inline(always)]
fn combine<const N: usize, const M: usize>(base: &[f64; N], coefs: [f64; M], k: &[[f64; N]; 6]) -> [f64; N] {
    let mut out = *base;
    for (j, c) in coefs.iter().enumerate() {
        for n in 0..N {
            out[n] += c * k[j][n];
        }
    }
    out
}

/// What every stage after the first shares.
struct Stage<'a, const N: usize, S: OdeSystem<N>> {
    sys: &'a S,
    lu: &'a Lu<N>,
    t: f64,
    h: f64,
    inv_h: f64,
    y: &'a [f64; N],
    dfdt: &'a [f64; N],
    stats: &'a mut SolverStats,
}

impl<const N: usize, S: OdeSystem<N>> Stage<'_, N, S> {
    /// Stage `i`: `k_i = M^-1 (f(t + c_i h, y + sum a_ij k_j) + sum (c_ij / h) k_j + h d_i f_t)`.
    #[inline(always)]
    fn run<const M: usize>(&mut self, k: &mut [[f64; N]; 6], i: usize, a: [f64; M], c: [f64; M], ci: f64, d: f64) {
        let yi = combine(self.y, a, k);
        let mut fi = [0.0; N];
        self.sys.rhs(self.t + ci * self.h, &yi, &mut fi);
        self.stats.rhs_evals += 1;
        let mut r = combine(&fi, c.map(|c| c * self.inv_h), k);
        for n in 0..N {
            r[n] += self.h * d * self.dfdt[n];
        }
        self.lu.solve(&mut r);
        k[i] = r;
    }
}

/// The order-3 dense output of RODAS on `[t, t + h]` at `theta` in [0, 1].
fn dense_output<const N: usize>(y0: &[f64; N], y1: &[f64; N], k: &[[f64; N]; 6], theta: f64) -> [f64; N] {
    let s1 = 1.0 - theta;
    let mut out = [0.0; N];
    for n in 0..N {
        let c2: f64 = (0..5).map(|j| DENSE2[j] * k[j][n]).sum();
        let c3: f64 = (0..5).map(|j| DENSE3[j] * k[j][n]).sum();
        out[n] = y0[n] * s1 + theta * (y1[n] + s1 * (c2 + theta * c3));
    }
    out
}

/// Root-mean-square of the error estimate weighted by `atol + rtol |y|`.
fn error_norm<const N: usize>(y: &[f64; N], y_new: &[f64; N], err: &[f64; N], atol: &[f64; N], rtol: &[f64; N]) -> f64 {
    let sum: f64 = (0..N)
        .map(|i| {
            let scale = atol[i] + rtol[i] * y[i].abs().max(y_new[i].abs());
            (err[i] / scale).powi(2)
        })
        .sum();
    (sum / N as f64).sqrt()
}

/// A first step from the weighted sizes of `y` and `f` (Hairer's heuristic).
fn initial_step<const N: usize>(y: &[f64; N], f: &[f64; N], atol: &[f64; N], rtol: &[f64; N]) -> f64 {
    let (mut dy, mut df) = (0.0, 0.0);
    for i in 0..N {
        let scale = atol[i] + rtol[i] * y[i].abs();
        dy += (y[i] / scale).powi(2);
        df += (f[i] / scale).powi(2);
    }
    let (dy, df) = ((dy / N as f64).sqrt(), (df / N as f64).sqrt());
    if dy < 1e-5 || df < 1e-5 { 1e-6 } else { (0.01 * dy / df).min(1e-3) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::samples;

    /// Van der Pol with eps = 1e-6 from (2, -0.66) to t = 2, the classic stiff
    /// test, against `y1(2) = 1.706167732170469` (Hairer-Wanner II's reference run).
    struct VanDerPol {
        eps: f64,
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
    struct Prothero {
        lambda: f64,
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

    #[test]
    fn van_der_pol_matches_the_reference_value() {
        let opts = SolverOptions { rtol: 1e-8, ..Default::default() };
        let mut end = [0.0; 2];
        solve(&VanDerPol { eps: 1e-6 }, 0.0, [2.0, -0.66], &[1e-8; 2], &[2.0], &opts, samples(|_, _, y| end = *y)).unwrap();
        assert!((end[0] - 1.706_167_732_170_469).abs() < 1e-6, "{end:?}");
    }

    /// Largest error of the samples between steps, with the step held at `h_max`.
    fn worst_dense_error(lambda: f64, h_max: f64, rtol: f64) -> (f64, SolverStats) {
        let times: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.00713).collect();
        let opts = SolverOptions { rtol, h_max, ..Default::default() };
        let mut worst: f64 = 0.0;
        let stats = solve(&Prothero { lambda }, 0.0, [1.0], &[rtol], &times, &opts, samples(|_, t, y: &[f64; 1]| {
            worst = worst.max((y[0] - t.cos()).abs());
        }))
        .unwrap();
        (worst, stats)
    }

    #[test]
    fn dense_output_tracks_the_exact_solution_between_steps() {
        let (worst, stats) = worst_dense_error(1e6, 0.01, 1e-9);
        assert!(worst < 2e-8, "worst {worst}");
        // Steps of 0.01 s over samples 7.13 ms apart: the steps must not follow the samples.
        assert!(stats.accepted_steps < 800, "{stats:?}");
    }

    #[test]
    fn dense_output_is_third_order() {
        // On a non-stiff problem the interpolant's error is O(h^4): halving the
        // step cuts it about 16 times; on a stiff one the order drops to 3 (8 times).
        let ratio = worst_dense_error(1.0, 0.4, 1.0).0 / worst_dense_error(1.0, 0.2, 1.0).0;
        assert!(ratio > 11.0 && ratio < 23.0, "non-stiff ratio {ratio}");
        let ratio = worst_dense_error(1e6, 0.4, 1.0).0 / worst_dense_error(1e6, 0.2, 1.0).0;
        assert!(ratio > 6.0 && ratio < 12.0, "stiff ratio {ratio}");
    }

    #[test]
    fn fourth_order_convergence() {
        // Halving the step (through h_max on a non-stiff problem) cuts the error by about 2^4.
        let err_at = |h: f64| {
            let opts = SolverOptions { rtol: 1.0, h_max: h, ..Default::default() };
            let mut end = 0.0;
            solve(&Prothero { lambda: 1.0 }, 0.0, [1.0], &[1.0], &[2.0], &opts, samples(|_, _, y| end = y[0])).unwrap();
            (end - 2f64.cos()).abs()
        };
        let ratio = err_at(0.1) / err_at(0.05);
        assert!(ratio > 12.0 && ratio < 24.0, "ratio {ratio}");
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
