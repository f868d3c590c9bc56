//! Rosenbrock methods of the RODAS family: 6 stages, order 4(3), L-stable
//! and stiffly accurate, with an order-3 dense output (Hairer and Wanner,
//! "Solving Ordinary Differential Equations II", 2nd ed., 1996, section IV.7).
//! Two coefficient sets: RODAS4 (Hairer and Wanner's) and RODAS4P
//! (Steinebach's), the default, which keeps its order where a mode's `h lambda`
//! is neither small nor large, the regime of the unit's chamber and
//! floating-piston modes: on the paper's test plan it takes 5 to 20 % fewer
//! steps at the same force error (examples/methods.rs; README, design).
//!
//! Besides, three L-stable, stiffly accurate methods of 4 stages and order 3(2), measured
//! against RODAS4 on the vehicles (docs/vehicle.md section 8.1) and kept as tested
//! experiments: RODAS3 (Sandu et al. 1997), ROS34PW2 (Rang and Angermann 2005) and
//! ROS3PRL2 (Rang 2014). None has a published dense output: their samples come from the
//! order-3 continuous extension of their own stages ([`continuous_extension`]; a cubic Hermite
//! interpolant of the step's end values and slopes in RODAS4's place made its samples' largest
//! errors on the vehicles 5.6 to 11.5 times its own dense output's, the r.m.s. 1.8 to 4.4 times).
//!
//! In the W-transformed form each stage solves
//! `(I/(h gamma) - J) k_i = f(t + c_i h, y + sum_j a_ij k_j) + sum_j (c_ij/h) k_j + h d_i f_t`,
//! the new state is the last stage's point plus the last `k` (stiffly accurate), and the error
//! estimate is the last `k` alone (the RODAS family, RODAS3) or `sum_j e_j k_j`.

use super::{Lu, Observer, OdeSystem, SolverFailure, SolverOptions, SolverStats};

/// The coefficients of a stiffly accurate Rosenbrock method in Hairer and Wanner's
/// W-transformed form: 6 stages of the RODAS family, with its order-3 dense output
/// `y(theta) = (1 - theta) y0 + theta (y1 + (1 - theta) (sum h2_j k_j + theta sum h3_j k_j))`,
/// or 4 stages of order 3(2) (with the dense output of [`continuous_extension`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tableau {
    pub name: &'static str,
    /// 6 or 4.
    pub stages: usize,
    pub gamma: f64,
    /// Stage abscissae `c_2, c_3, c_4` (6 stages: `c_5 = c_6 = 1`; 4 stages: `c_2, c_3`, `c_4 = 1`).
    pub c: [f64; 3],
    /// `d_1 .. d_4`, the weights of `f_t` (6 stages: `d_5 = d_6 = 0`; 4 stages: `d_4 = 0`).
    pub d: [f64; 4],
    /// `a_21; a_31 a_32; a_41 .. a_43; a_51 .. a_54`, row by row (6 stages: row 6 is row 5
    /// and `a_65 = 1`; 4 stages: the first 6).
    pub a: [f64; 10],
    /// `C_21; C_31 C_32; ...; C_61 .. C_65`, row by row (4 stages: the first 6).
    pub cc: [f64; 15],
    pub h2: [f64; 5],
    pub h3: [f64; 5],
    /// 4 stages: the error estimate's weights `e_1 .. e_4` of the `k`s (6 stages: `k_6` alone).
    pub e: [f64; 4],
}

/// RODAS4 (Hairer and Wanner, 1996, section IV.7; the `RODAS` code's set 1).
pub const RODAS4: Tableau = Tableau {
    name: "RODAS4",
    stages: 6,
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
    e: [0.0; 4],
};

/// RODAS4P (Steinebach, 1995, "Order-reduction of ROW-methods for DAEs and
/// method of lines applications", TH Darmstadt preprint 1741): RODAS4's
/// structure with coefficients that keep order 4 on the Prothero-Robinson
/// problem `y' = lambda (y - g(t)) + g'(t)` for any `h lambda`.
pub const RODAS4P: Tableau = Tableau {
    name: "RODAS4P",
    stages: 6,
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
    e: [0.0; 4],
};

/// Pads a 4-stage method's 6 coefficients of a row-by-row table.
const fn first6<const M: usize>(v: [f64; 6]) -> [f64; M] {
    let mut out = [0.0; M];
    let mut i = 0;
    while i < 6 {
        out[i] = v[i];
        i += 1;
    }
    out
}

/// RODAS3 (Sandu, Verwer, Blom, Spee, Carmichael and Potra, 1997, "Benchmarking stiff ODE
/// solvers for atmospheric chemistry problems II: Rosenbrock solvers", Atmospheric Environment
/// 31, 3459-3472): 4 stages, order 3(2), L-stable, stiffly accurate, `gamma = 1/2`. Stage 2
/// sits at the step's start (`a_21 = c_2 = 0`), so a step costs two new right-hand sides; the
/// embedded solution is stage 4's point, the error estimate `k_4`.
pub const RODAS3: Tableau = Tableau {
    name: "RODAS3",
    stages: 4,
    gamma: 0.5,
    c: [0.0, 1.0, 0.0],
    d: [0.5, 1.5, 0.0, 0.0],
    a: first6([0.0, 2.0, 0.0, 2.0, 0.0, 1.0]),
    cc: first6([4.0, 1.0, -1.0, 1.0, -1.0, -8.0 / 3.0]),
    h2: [0.0; 5],
    h3: [0.0; 5],
    e: [0.0, 0.0, 0.0, 1.0],
};

/// ROS34PW2 (Rang and Angermann, 2005, "New Rosenbrock W-methods of order 3 for partial
/// differential algebraic equations of index 1", BIT 45, 761-787): 4 stages, order 3(2),
/// L-stable, stiffly accurate, `gamma` = 0.4358665215 (the one of SDIRK3); its order holds
/// with any approximation of the Jacobian (a W-method). W-transformed from the paper's table.
pub const ROS34PW2: Tableau = Tableau {
    name: "ROS34PW2",
    stages: 4,
    gamma: 0.435_866_521_508_459,
    c: [0.871_733_043_016_918, 0.731_579_957_788_852_4, 0.0],
    d: [0.435_866_521_508_459, -0.435_866_521_508_459, -0.413_333_376_233_886_5, 0.0],
    a: first6([2.0, 1.419_217_317_455_764_7, -0.259_232_211_672_969_7, 4.184_760_482_319_16, -0.285_192_017_355_495_93, 2.294_280_360_279_042]),
    cc: first6([
        -4.588_560_720_558_084,
        -4.184_760_482_319_16, 0.285_192_017_355_495_93,
        -6.368_179_200_128_359, -6.795_620_944_466_837, 2.870_098_604_331_056_3,
    ]),
    h2: [0.0; 5],
    h3: [0.0; 5],
    e: [0.277_749_947_647_968_1, -1.403_239_895_175_999_2, 1.772_630_127_667_550_7, 0.5],
};

/// ROS3PRL2 (Rang, 2014, "The Prothero and Robinson example: convergence studies for
/// Runge-Kutta and Rosenbrock-Wanner methods", TU Braunschweig): 4 stages, order 3(2),
/// L-stable, stiffly accurate, built to keep its order on the Prothero-Robinson problem (as
/// RODAS4P). Stage 4 sits where stage 3 does, so a step
/// costs two new right-hand sides.
pub const ROS3PRL2: Tableau = Tableau {
    name: "ROS3PRL2",
    stages: 4,
    gamma: 0.435_866_521_508_459,
    c: [1.307_599_564_525_38, 1.0, 0.0],
    d: [0.435_866_521_508_459, -0.871_733_043_016_921, -0.833_986_596_704_041_2, 0.0],
    a: first6([3.000_000_000_000_007, 4.588_560_720_558_092, 1.147_140_180_139_521, 4.588_560_720_558_092, 1.147_140_180_139_521, 0.0]),
    cc: first6([
        -6.882_841_080_837_141,
        -12.579_179_703_104_524, -2.947_512_718_085_718_6,
        3.556_592_450_580_385, -0.466_312_431_512_833_7, 3.545_260_255_335_102,
    ]),
    h2: [0.0; 5],
    h3: [0.0; 5],
    e: [0.880_863_626_290_398_2, 0.304_116_749_311_421_3, 0.142_484_718_428_912_64, 0.261_315_063_833_776_34],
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
    let four = opts.method.stages == 4;
    let mut control = Controller::new(if four { 2 } else { 3 });
    let extension = four.then(|| continuous_extension(opts.method));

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
        err: sys.zeros(),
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

        let at = Try { sys, t, y: &y, f0: &f0, jac: &jac, dfdt: &dfdt, h, tab: opts.method, atol, rtol: &rtol };
        let tried = if four { step4(&at, &mut stats, &mut w) } else { rodas_step(&at, &mut stats, &mut w) };
        let err = match tried {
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
                if let Some(ext) = &extension {
                    let Work { k, y_new: _, ys, .. } = &mut w;
                    frame.samples_to(sys, sample_times, t, h, t_new, ys, &mut observer, |theta, out| extension_at(ext, &y, k, theta, out));
                } else {
                    dense_sums(opts.method, &w.k, &mut w.c2, &mut w.c3);
                    let Work { c2, c3, y_new, ys, .. } = &mut w;
                    frame.samples_to(sys, sample_times, t, h, t_new, ys, &mut observer, |theta, out| dense_at(&y, y_new, c2, c3, theta, out));
                }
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
    /// A 4-stage method's error estimate.
    err: S::State,
    lu: S::Factor,
}

/// What a try of a step reads: its start `(t, y)` with `f(t, y)`, the Jacobian and `f_t`
/// there, its size `h`, the method, and the error weights.
struct Try<'a, S: Rosenbrock> {
    sys: &'a S,
    t: f64,
    y: &'a S::State,
    f0: &'a S::State,
    jac: &'a S::Jacobian,
    dfdt: &'a S::State,
    h: f64,
    tab: &'a Tableau,
    atol: &'a [f64],
    rtol: &'a S::State,
}

impl<S: Rosenbrock> Try<'_, S> {
    /// Every method's first stage: the stage matrix `I/(h gamma) - J` factorised into `w.lu`,
    /// and `k_1` from `f(t, y) + h d_1 f_t`.
    #[inline(always)]
    fn first_stage(&self, stats: &mut SolverStats, w: &mut Work<S>) -> Result<(), String> {
        let &Try { sys, f0, jac, dfdt, h, tab, .. } = self;
        if !sys.factor(jac, 1.0 / (h * tab.gamma), &mut w.lu) {
            return Err("singular stage matrix".to_string());
        }
        stats.decompositions += 1;
        lincomb(w.k[0].as_mut(), Some(f0.as_ref()), [], [], Some((h * tab.d[0], dfdt.as_ref())));
        sys.solve_factored(&w.lu, &mut w.k[0]);
        Ok(())
    }
}

/// A try's error norm, or why it has none.
#[inline(always)]
fn finite_norm((finite, norm): (bool, f64)) -> Result<f64, String> {
    if finite {
        Ok(norm)
    } else {
        Err("non-finite state in a stage".into())
    }
}

/// One step of size `h` of the method `tab`: the new state into `w.y_new`, the six stage vectors
/// into `w.k`; returns the error norm ([`error_norm`] of `k_6`).
#[inline(always)]
fn rodas_step<S: Rosenbrock>(at: &Try<S>, stats: &mut SolverStats, w: &mut Work<S>) -> Result<f64, String> {
    at.first_stage(stats, w)?;
    let &Try { sys, t, y, dfdt, h, tab, atol, rtol, .. } = at;
    let inv_h = 1.0 / h;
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
    finite_norm(new_state(y_new, yi, k6, k6, y, atol, rtol))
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
/// the estimate `err` (the same sums in the same order).
#[inline(always)]
fn new_state<V: AsRef<[f64]> + AsMut<[f64]>>(y_new: &mut V, yi: &V, k_last: &V, err: &V, y: &V, atol: &[f64], rtol: &V) -> (bool, f64) {
    let o = y_new.as_mut();
    let n = o.len();
    let (yi, k, e, y, atol, rtol) = (&yi.as_ref()[..n], &k_last.as_ref()[..n], &err.as_ref()[..n], &y.as_ref()[..n], &atol[..n], &rtol.as_ref()[..n]);
    // `v * 0` is NaN exactly where `v` is not finite.
    let (mut nan, mut sum) = (0.0, 0.0);
    for i in 0..n {
        let v = yi[i] + k[i];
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
        self.point(k, a, ci);
        self.finish(k, i, c, d, None);
    }

    /// A stage's point `yi = y + sum a_ij k_j` and `fi = f(t + c_i h, yi)`.
    #[inline(always)]
    fn point<const M: usize>(&mut self, k: &[S::State; 6], a: [f64; M], ci: f64) {
        lincomb(self.yi.as_mut(), Some(self.y.as_ref()), a, first(k), None);
        self.sys.rhs(self.t + ci * self.h, self.yi, self.fi);
        self.stats.rhs_evals += 1;
    }

    /// `k_i` from its point's `f` (`fi`, or `f` where the stage reuses another's).
    #[inline(always)]
    fn finish<const M: usize>(&mut self, k: &mut [S::State; 6], i: usize, c: [f64; M], d: Option<f64>, f: Option<&S::State>) {
        let (done, rest) = k.split_at_mut(i);
        let r = &mut rest[0];
        let tail = d.map(|d| (self.h * d, self.dfdt.as_ref()));
        let f = f.unwrap_or(self.fi);
        lincomb(r.as_mut(), Some(f.as_ref()), c.map(|c| c * self.inv_h), first(done), tail);
        self.sys.solve_factored(self.lu, r);
    }
}

/// One step of size `h` of a 4-stage method `tab`, as [`rodas_step`]: a stage whose point is
/// the step's start (`a_21 = c_2 = 0`) takes `f(t, y)`, one whose point is the stage's before
/// takes its `f`.
#[inline(always)]
fn step4<S: Rosenbrock>(at: &Try<S>, stats: &mut SolverStats, w: &mut Work<S>) -> Result<f64, String> {
    at.first_stage(stats, w)?;
    let &Try { sys, t, y, f0, dfdt, h, tab, atol, rtol, .. } = at;
    let inv_h = 1.0 / h;
    let (a, c, e) = (&tab.a, &tab.cc, &tab.e);
    let Work { k, yi, fi, y_new, err, lu, .. } = w;
    let mut st = Stage { sys, lu, t, h, inv_h, y, dfdt, stats, yi, fi };
    if a[0] == 0.0 && tab.c[0] == 0.0 {
        st.finish(k, 1, [c[0]], Some(tab.d[1]), Some(f0));
    } else {
        st.run(k, 1, [a[0]], [c[0]], tab.c[0], Some(tab.d[1]));
    }
    st.run(k, 2, [a[1], a[2]], [c[1], c[2]], tab.c[1], Some(tab.d[2]));
    // Stage 4 at `t + h` (`d_4 = 0`).
    if [a[3], a[4], a[5]] == [a[1], a[2], 0.0] && tab.c[1] == 1.0 {
        st.finish(k, 3, [c[3], c[4], c[5]], None, None);
    } else {
        st.run(k, 3, [a[3], a[4], a[5]], [c[3], c[4], c[5]], 1.0, None);
    }
    st.stats.linear_solves += 4;
    let [.., k4] = &k[..4] else { unreachable!() };
    let estimate = if *e == [0.0, 0.0, 0.0, 1.0] {
        k4
    } else {
        lincomb(err.as_mut(), None, *e, first(&k[..]), None);
        &*err
    };
    finite_norm(new_state(y_new, yi, k4, estimate, y, atol, rtol))
}

/// A 4-stage method's dense output `y(theta) = y0 + sum_j (sum_p M_pj theta^p) k_j`, `p` = 1..3:
/// the weights `b(theta)` (standard form) that meet the order conditions up to order 3 with
/// `theta` in the step's place (Hairer and Wanner, section IV.7, dense output):
/// `sum b_i = theta`, `sum b_i beta'_i = theta^2/2 - gamma theta`, `sum b_i alpha_i^2 = theta^3/3`,
/// `sum b_i beta_ik beta'_k = theta^3/6 - gamma theta^2 + gamma^2 theta`; four conditions on four
/// weights, so one solution, order 3 at every `theta` and the method's own step at `theta = 1`.
/// Returned in the W-transformed form, `M_p = b_p Gamma^-1`.
pub(super) fn continuous_extension(tab: &Tableau) -> [[f64; 4]; 3] {
    let g = tab.gamma;
    let (a, c) = (&tab.a, &tab.cc);
    let (mut aw, mut ginv) = ([[0.0; 4]; 4], [[0.0; 4]; 4]);
    let mut at = 0;
    for i in 1..4 {
        for j in 0..i {
            aw[i][j] = a[at];
            ginv[i][j] = -c[at];
            at += 1;
        }
    }
    for (i, row) in ginv.iter_mut().enumerate() {
        row[i] = 1.0 / g;
    }
    // Gamma = (I / gamma - C)^-1 by forward substitution, column by column.
    let mut gm = [[0.0; 4]; 4];
    for col in 0..4 {
        for i in col..4 {
            let mut v = if i == col { 1.0 } else { 0.0 };
            for j in col..i {
                v -= ginv[i][j] * gm[j][col];
            }
            gm[i][col] = v * g;
        }
    }
    // alpha = A Gamma; beta = alpha + Gamma below the diagonal.
    let mut beta = [[0.0; 4]; 4];
    let mut alpha_sum = [0.0; 4];
    for i in 0..4 {
        for j in 0..4 {
            let alpha: f64 = (0..4).map(|k| aw[i][k] * gm[k][j]).sum();
            alpha_sum[i] += alpha;
            if j < i {
                beta[i][j] = alpha + gm[i][j];
            }
        }
    }
    let bp: Vec<f64> = beta.iter().map(|r| r.iter().sum()).collect();
    let mut m = [[1.0; 4], [0.0; 4], [0.0; 4], [0.0; 4]];
    for i in 0..4 {
        m[1][i] = bp[i];
        m[2][i] = alpha_sum[i] * alpha_sum[i];
        m[3][i] = (0..4).map(|k| beta[i][k] * bp[k]).sum();
    }
    // The right-hand sides' coefficients of theta, theta^2, theta^3.
    let rhs = [[1.0, 0.0, 0.0], [-g, 0.5, 0.0], [0.0, 0.0, 1.0 / 3.0], [g * g, -g, 1.0 / 6.0]];
    let solved: Option<Vec<[f64; 4]>> = (0..3).map(|p| solve4(m, [rhs[0][p], rhs[1][p], rhs[2][p], rhs[3][p]])).collect();
    let b = solved.unwrap_or_else(|| {
        // No order-3 extension (RODAS3: stages 3 and 4 alike in every condition, which then ask
        // two things of b_3 + b_4): order 2, `b(theta) = theta (b - v) + theta^2 v` with the
        // smallest `v` of `sum v_i = 0`, `sum v_i beta'_i = 1/2` (the step's own `b` meets the rest).
        let bw = [aw[3][0], aw[3][1], aw[3][2], 1.0];
        let b1: Vec<f64> = (0..4).map(|j| (0..4).map(|i| bw[i] * gm[i][j]).sum()).collect();
        let (s11, s12, s22) = (4.0, bp.iter().sum::<f64>(), bp.iter().map(|v| v * v).sum::<f64>());
        let det = s11 * s22 - s12 * s12;
        let (l1, l2) = (-s12 * 0.5 / det, s11 * 0.5 / det);
        let v: [f64; 4] = std::array::from_fn(|i| l1 + l2 * bp[i]);
        vec![std::array::from_fn(|i| b1[i] - v[i]), v, [0.0; 4]]
    });
    let mut out = [[0.0; 4]; 3];
    for (p, row) in out.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..4).map(|i| b[p][i] * ginv[i][j]).sum();
        }
    }
    out
}

/// `x` with `m x = r` (Gaussian elimination, partial pivoting); `None` when `m` is singular.
fn solve4(mut m: [[f64; 4]; 4], mut r: [f64; 4]) -> Option<[f64; 4]> {
    for col in 0..4 {
        let p = (col..4).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs())).unwrap_or(col);
        if m[p][col].abs() < 1e-12 {
            return None;
        }
        m.swap(col, p);
        r.swap(col, p);
        for i in col + 1..4 {
            let f = m[i][col] / m[col][col];
            for j in col..4 {
                m[i][j] -= f * m[col][j];
            }
            r[i] -= f * r[col];
        }
    }
    let mut x = [0.0; 4];
    for i in (0..4).rev() {
        x[i] = (r[i] - (i + 1..4).map(|j| m[i][j] * x[j]).sum::<f64>()) / m[i][i];
    }
    Some(x)
}

/// [`continuous_extension`]'s interpolant at `theta` in [0, 1] of a step from `y0` with stages `k`.
fn extension_at<V: AsRef<[f64]> + AsMut<[f64]>>(ext: &[[f64; 4]; 3], y0: &V, k: &[V; 6], theta: f64, out: &mut V) {
    let w: [f64; 4] = std::array::from_fn(|j| theta * (ext[0][j] + theta * (ext[1][j] + theta * ext[2][j])));
    lincomb(out.as_mut(), Some(y0.as_ref()), w, first(&k[..]), None);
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

    /// The 4-stage methods of order 3(2).
    const FOUR: [&Tableau; 3] = [&RODAS3, &ROS34PW2, &ROS3PRL2];

    /// A W-transformed method back in Hairer and Wanner's standard form (section IV.7):
    /// `Gamma = (I / gamma - C)^-1`, `alpha = A Gamma`, `b = m Gamma`, `b^ = (m - e) Gamma`,
    /// with `m` the new state's weights and `e` the error estimate's.
    struct Standard {
        s: usize,
        gamma: f64,
        alpha: [[f64; 6]; 6],
        /// `beta = alpha + Gamma` below the diagonal.
        beta: [[f64; 6]; 6],
        /// Row sums of `Gamma` (its diagonal included).
        gamma_sum: [f64; 6],
        b: [f64; 6],
        b_hat: [f64; 6],
    }

    fn standard(t: &Tableau) -> Standard {
        let s = t.stages;
        let row = |tab: &[f64], i: usize, j: usize| tab[(i - 1) * i / 2 + j]; // row i >= 1, column j < i (0-based)
        let (mut a, mut c) = ([[0.0; 6]; 6], [[0.0; 6]; 6]);
        for i in 1..s {
            for j in 0..i {
                c[i][j] = row(&t.cc, i, j);
                // 6 stages: row 6 is row 5 and a_65 = 1.
                a[i][j] = if s == 6 && i == 5 { if j == 4 { 1.0 } else { row(&t.a, 4, j) } } else { row(&t.a, i, j) };
            }
        }
        let (mut m, mut e) = ([0.0; 6], [0.0; 6]);
        m[..s - 1].copy_from_slice(&a[s - 1][..s - 1]);
        m[s - 1] = 1.0;
        if s == 6 {
            e[5] = 1.0;
        } else {
            e[..4].copy_from_slice(&t.e);
        }
        // Gamma = (I / gamma - C)^-1, lower triangular: forward substitution column by column.
        let mut g = [[0.0; 6]; 6];
        for col in 0..s {
            for i in col..s {
                let mut v = if i == col { 1.0 } else { 0.0 };
                for j in col..i {
                    v += c[i][j] * g[j][col];
                }
                g[i][col] = v * t.gamma;
            }
        }
        let mut st = Standard { s, gamma: t.gamma, alpha: [[0.0; 6]; 6], beta: [[0.0; 6]; 6], gamma_sum: [0.0; 6], b: [0.0; 6], b_hat: [0.0; 6] };
        for i in 0..s {
            for j in 0..s {
                st.alpha[i][j] = (0..s).map(|k| a[i][k] * g[k][j]).sum();
                st.b[j] += m[i] * g[i][j];
                st.b_hat[j] += (m[i] - e[i]) * g[i][j];
            }
            st.gamma_sum[i] = g[i].iter().sum();
        }
        for i in 0..s {
            for j in 0..i {
                st.beta[i][j] = st.alpha[i][j] + g[i][j];
            }
        }
        st
    }

    impl Standard {
        /// The residuals of the order conditions up to `order` of the weights `b`
        /// (Hairer and Wanner, Table IV.7.1; `beta'_i = sum_j<i beta_ij`, `alpha_i = sum_j alpha_ij`).
        fn residuals(&self, b: &[f64; 6], order: usize) -> Vec<f64> {
            let (s, g) = (self.s, self.gamma);
            let al: Vec<f64> = (0..s).map(|i| self.alpha[i].iter().sum()).collect();
            let bp: Vec<f64> = (0..s).map(|i| self.beta[i].iter().sum()).collect();
            let sum = |f: &dyn Fn(usize) -> f64| (0..s).map(f).sum::<f64>();
            let mut r = vec![sum(&|i| b[i]) - 1.0];
            if order >= 2 {
                r.push(sum(&|i| b[i] * bp[i]) - (0.5 - g));
            }
            if order >= 3 {
                r.push(sum(&|i| b[i] * al[i] * al[i]) - 1.0 / 3.0);
                r.push(sum(&|i| b[i] * sum(&|k| self.beta[i][k] * bp[k])) - (1.0 / 6.0 - g + g * g));
            }
            if order >= 4 {
                r.push(sum(&|i| b[i] * al[i].powi(3)) - 0.25);
                r.push(sum(&|i| b[i] * al[i] * sum(&|k| self.alpha[i][k] * bp[k])) - (1.0 / 8.0 - g / 3.0));
                r.push(sum(&|i| b[i] * sum(&|k| self.beta[i][k] * al[k] * al[k])) - (1.0 / 12.0 - g / 3.0));
                r.push(sum(&|i| b[i] * sum(&|k| self.beta[i][k] * sum(&|l| self.beta[k][l] * bp[l]))) - (1.0 / 24.0 - g / 2.0 + 1.5 * g * g - g.powi(3)));
            }
            r
        }
    }

    #[test]
    fn every_tableau_meets_its_order_conditions() {
        for (t, order) in [(&RODAS4, 4), (&RODAS4P, 4), (&RODAS3, 3), (&ROS34PW2, 3), (&ROS3PRL2, 3)] {
            let st = standard(t);
            for (what, b, p) in [("b", &st.b, order), ("b^", &st.b_hat, order - 1)] {
                let r = st.residuals(b, p);
                assert!(r.iter().all(|v| v.abs() < 1e-11), "{} {what}: {r:?}", t.name);
            }
            // The abscissae and the weights of f_t are the row sums of alpha and Gamma.
            let c: Vec<f64> = if t.stages == 6 { vec![0.0, t.c[0], t.c[1], t.c[2], 1.0, 1.0] } else { vec![0.0, t.c[0], t.c[1], 1.0] };
            for i in 0..t.stages {
                let alpha_i: f64 = st.alpha[i].iter().sum();
                assert!((alpha_i - c[i]).abs() < 1e-11, "{} c_{}: {alpha_i} against {}", t.name, i + 1, c[i]);
                let d = if i < 4 { t.d[i] } else { 0.0 };
                assert!((st.gamma_sum[i] - d).abs() < 1e-11, "{} d_{}: {} against {d}", t.name, i + 1, st.gamma_sum[i]);
            }
            // Stiffly accurate: b is the last row of beta (with gamma), so R(infinity) = 0 (L-stable).
            let s = t.stages;
            for j in 0..s {
                let last_row = if j == s - 1 { t.gamma } else { st.beta[s - 1][j] };
                assert!((st.b[j] - last_row).abs() < 1e-11, "{} b_{}", t.name, j + 1);
            }
        }
    }

    #[test]
    fn the_continuous_extension_meets_its_conditions_and_ends_on_the_step() {
        for t in FOUR {
            let ext = continuous_extension(t);
            let st = standard(t);
            // At theta = 1 the weights are the new state's: a_4j and 1.
            let m = [t.a[3], t.a[4], t.a[5], 1.0];
            for j in 0..4 {
                let sum = ext[0][j] + ext[1][j] + ext[2][j];
                assert!((sum - m[j]).abs() < 1e-10, "{} m_{}: {sum} against {}", t.name, j + 1, m[j]);
            }
            // Back in standard form at theta = 0.3 the order conditions with theta hold.
            let theta: f64 = 0.3;
            let mw: Vec<f64> = (0..4).map(|j| theta * (ext[0][j] + theta * (ext[1][j] + theta * ext[2][j]))).collect();
            // b(theta) = m(theta) Gamma: Gamma from the standard form's beta and alpha is not kept, so
            // check through the identity b = m Gamma with Gamma = (I / gamma - C)^-1 recomputed.
            let mut g = [[0.0; 4]; 4];
            let row = |i: usize, j: usize| t.cc[(i - 1) * i / 2 + j];
            for col in 0..4 {
                for i in col..4 {
                    let mut v = if i == col { 1.0 } else { 0.0 };
                    for j in col..i {
                        v += row(i, j) * g[j][col];
                    }
                    g[i][col] = v * t.gamma;
                }
            }
            let b: Vec<f64> = (0..4).map(|j| (0..4).map(|i| mw[i] * g[i][j]).sum()).collect();
            let al: Vec<f64> = (0..4).map(|i| st.alpha[i].iter().sum()).collect();
            let bp: Vec<f64> = (0..4).map(|i| st.beta[i].iter().sum()).collect();
            let gm = t.gamma;
            let sum = |f: &dyn Fn(usize) -> f64| (0..4).map(f).sum::<f64>();
            let r = [
                sum(&|i| b[i]) - theta,
                sum(&|i| b[i] * bp[i]) - (theta * theta / 2.0 - gm * theta),
                sum(&|i| b[i] * al[i] * al[i]) - theta.powi(3) / 3.0,
                sum(&|i| b[i] * sum(&|k| st.beta[i][k] * bp[k])) - (theta.powi(3) / 6.0 - gm * theta * theta + gm * gm * theta),
            ];
            // RODAS3's stages admit no order-3 extension: its is of order 2.
            let order = if t.name == "RODAS3" { 2 } else { 4 };
            assert!(r[..order].iter().all(|v| v.abs() < 1e-11), "{}: {r:?}", t.name);
            if order == 2 {
                assert!(r[2].abs() > 1e-3 || r[3].abs() > 1e-3, "{}: {r:?}", t.name);
            }
        }
    }

    #[test]
    fn the_four_stage_methods_converge_as_h_cubed() {
        // Non-stiff (lambda = 1): halving the step cuts the end error about 2^3 = 8 times.
        for method in FOUR {
            let ratio = prothero_error(method, 1.0, 0.1) / prothero_error(method, 1.0, 0.05);
            assert!(ratio > 6.5 && ratio < 10.0, "{}: ratio {ratio}", method.name);
        }
    }

    #[test]
    fn the_four_stage_methods_solve_van_der_pol_and_interpolate() {
        for method in FOUR {
            let opts = SolverOptions { rtol: 1e-8, method, ..Default::default() };
            let mut end = [0.0; 2];
            solve(&VanDerPol { eps: 1e-6 }, 0.0, [2.0, -0.66], &[1e-8; 2], &[2.0], &opts, samples(|_, _, y| end = *y)).unwrap();
            assert!((end[0] - 1.706_167_732_170_469).abs() < 1e-5, "{}: {end:?}", method.name);
            // Samples between steps on the stiff problem (lambda 1e6) at rtol 1e-9: the
            // continuous extension holds the exact solution to the steps' own error (RODAS3, not
            // built for it, loses order on the Prothero-Robinson problem, and its extension is of order 2).
            let (worst, _) = worst_dense_error(method, 1e6, 0.01, 1e-9);
            assert!(worst < if method.name == "RODAS3" { 5e-6 } else { 2e-8 }, "{}: worst {worst}", method.name);
            // On a non-stiff one halving the steps cuts the interpolant's error about 8 times.
            let ratio = worst_dense_error(method, 1.0, 0.4, 1.0).0 / worst_dense_error(method, 1.0, 0.2, 1.0).0;
            assert!(ratio > 6.0 && ratio < 17.0, "{} interpolant ratio {ratio}", method.name);
        }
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
