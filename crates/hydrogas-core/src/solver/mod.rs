//! The integrator: generic over any small stiff ODE system, it knows
//! nothing of hydraulics. A model implements [`OdeSystem`]; the solver
//! returns its state at the requested sample times.

mod esdirk;
mod linalg;
mod rodas;

pub use esdirk::{integrate_esdirk, solve_esdirk, Esdirk, Newton, ESDIRK3, ESDIRK4};
pub use linalg::{BlockLu, DenseLu, Lu};
pub use rodas::{integrate, solve, Rosenbrock, Tableau, Watch, RODAS3, RODAS4, RODAS4P, ROS34PW2, ROS3PRL2};

/// The integrators a run may name, the default first. RODAS3 (order 3, 4 stages) rides several
/// stations for fewer instructions than RODAS4 at equal error (docs/vehicle.md section 8.1).
pub const METHODS: [&Tableau; 3] = [&RODAS4P, &RODAS4, &RODAS3];

/// The integrator called `name` (any case: "rodas4p", "RODAS4").
pub fn method_named(name: &str) -> Option<&'static Tableau> {
    METHODS.into_iter().find(|m| m.name.eq_ignore_ascii_case(name))
}

/// A first-order system `dy/dt = f(t, y)` of `N` states with its analytic
/// Jacobian, as the Rosenbrock stages need it.
pub trait OdeSystem<const N: usize> {
    /// `dy/dt = f(t, y)`.
    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]);
    /// `J[i][j] = d f_i / d y_j`.
    fn jacobian(&self, t: f64, y: &[f64; N], jac: &mut [[f64; N]; N]);
    /// `d f / d t` at fixed `y` (non-autonomous systems: the imposed motion);
    /// `f` is `f(t, y)`, already known to the solver, for models that reuse it.
    fn time_derivative(&self, t: f64, y: &[f64; N], f: &[f64; N], dfdt: &mut [f64; N]);
    /// How much of `rtol` applies to each state: 1 where a state's size sets
    /// its accuracy, 0 for a state measured from an arbitrary origin (a mass
    /// change, a volume change), whose `atol` alone says how exact it must be.
    fn relative_weights(&self) -> [f64; N] {
        [1.0; N]
    }
    /// Puts an accepted step's state, and each sample's, back on what the model knows exactly
    /// (a state that integrates a known function of time, reset to that
    /// integral), so that such a state's error never accumulates (Hairer,
    /// Lubich and Wanner, "Geometric Numerical Integration", section IV.4).
    fn project(&self, _t: f64, _y: &mut [f64; N]) {}
    /// Why `y` lies outside the model's domain (a volume at zero, say), if it does.
    /// A step that lands there is retried smaller; one that cannot avoid it fails.
    fn domain_error(&self, _t: f64, _y: &[f64; N]) -> Option<String> {
        None
    }
    /// Why the steps shrank to nothing at `(t, y)`, in the model's words (a
    /// volume going to zero), if the model can tell: one event then reads
    /// the same whichever way the last steps failed (past the domain, or
    /// the error test short of it), whatever the method and tolerance.
    fn collapse_reason(&self, _t: f64, _y: &[f64; N]) -> Option<String> {
        None
    }
}

/// The reason a model gives when one of its `volumes` (with their names and
/// sizes at mid-stroke) has gone to zero: below a millionth of its size.
pub fn vanishing_volume(volumes: &[f64], names: &[&str], sizes: &[f64]) -> Option<String> {
    volumes
        .iter()
        .zip(names)
        .zip(sizes)
        .find(|((v, _), size)| !(**v > 1e-6 * **size))
        .map(|((_, name), _)| format!("the {name} volume went to zero"))
}

/// What a solve reports as it goes: the state at every sample time, and
/// (for monitors that must not miss what happens between samples) after
/// every accepted step. A closure `|k, t, y|` is an observer of samples.
pub trait Observer<const N: usize> {
    /// Sample `k`, at `t`.
    fn sample(&mut self, k: usize, t: f64, y: &[f64; N]);
    /// An accepted step ending at `t`.
    fn step(&mut self, _t: f64, _y: &[f64; N]) {}
}

impl<const N: usize, O: Observer<N> + ?Sized> Observer<N> for &mut O {
    fn sample(&mut self, k: usize, t: f64, y: &[f64; N]) {
        (**self).sample(k, t, y)
    }
    fn step(&mut self, t: f64, y: &[f64; N]) {
        (**self).step(t, y)
    }
}

/// An observer of the samples alone, made by [`samples`].
pub struct Samples<F>(F);

/// Observes the samples with `f(k, t, y)`.
pub fn samples<const N: usize, F: FnMut(usize, f64, &[f64; N])>(f: F) -> Samples<F> {
    Samples(f)
}

impl<const N: usize, F: FnMut(usize, f64, &[f64; N])> Observer<N> for Samples<F> {
    fn sample(&mut self, k: usize, t: f64, y: &[f64; N]) {
        (self.0)(k, t, y)
    }
}

/// Error control and budget of one solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverOptions {
    /// Relative tolerance on every state.
    pub rtol: f64,
    /// Most steps (accepted and rejected) before the solve gives up.
    pub step_budget: usize,
    /// Largest step allowed (s); `f64::INFINITY` for none.
    pub h_max: f64,
    /// The Rosenbrock method's coefficients (one of [`METHODS`]; RODAS4P by default).
    pub method: &'static Tableau,
    /// The first step to try (s); 0 for the solver's own estimate. A solve
    /// that continues an earlier one (a co-simulation step) passes the step
    /// the earlier one had reached, so the controller need not find it again.
    pub first_step: f64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions { rtol: 1e-6, step_budget: 2_000_000, h_max: f64::INFINITY, method: &RODAS4P, first_step: 0.0 }
    }
}

/// Work counters of one solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolverStats {
    pub accepted_steps: usize,
    pub rejected_steps: usize,
    pub rhs_evals: usize,
    pub jacobian_evals: usize,
    pub decompositions: usize,
    pub linear_solves: usize,
    /// Stage iterations of an implicit method ([`integrate_esdirk`]; 0 for a Rosenbrock one).
    pub newton_iterations: usize,
    /// Steps an implicit method retried smaller because its iterations did not converge
    /// (counted among `rejected_steps` too).
    pub newton_failures: usize,
    /// The step (s) the controller would take next, had the solve gone on
    /// (the last step's own size where it was cut short to end on the last sample):
    /// where a solve continued from the end ([`SolverOptions::first_step`]) can start.
    pub next_step: f64,
}

/// A solve that could not go on: where it stopped, in what state, and why.
/// Its message says when and why; the state (a vehicle's has tens of unnamed
/// values) stays out of it, for a program to read (Python's `SolverError.state`).
#[derive(Clone, Debug, PartialEq)]
pub struct SolverFailure {
    pub time: f64,
    pub state: Vec<f64>,
    pub reason: String,
}

impl std::fmt::Display for SolverFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "solver stopped at t = {} s: {}", crate::error::human(self.time), self.reason)
    }
}

impl std::error::Error for SolverFailure {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_method_is_found_by_its_name_in_any_case() {
        assert_eq!(method_named("rodas4p"), Some(&RODAS4P));
        assert_eq!(method_named("RODAS4"), Some(&RODAS4));
        assert_eq!(method_named("rodas3"), Some(&RODAS3));
        assert_eq!(method_named("radau"), None);
        assert_eq!(SolverOptions::default().method, METHODS[0]);
    }
}
