//! The measurement that chose the integrator's coefficients: the paper's plan
//! (1-5 Hz x 10-50 mm, 5 cycles of 720 samples) under RODAS4 and RODAS4P at a
//! few tolerances, each run's steps and largest force error against a tight
//! reference (RODAS4 at rtol 1e-11). Prints one JSON line.
//!
//! cargo run --release --example methods

use hydrogas_core::excitation::{Excitation, Sine};
use hydrogas_core::params::PaperParameters;
use hydrogas_core::simulate::{simulate, RunOptions};
use hydrogas_core::solver::{Tableau, RODAS4, RODAS4P};
use hydrogas_core::unit::PaperUnit;

fn main() {
    let unit = PaperUnit::new(PaperParameters::bmr());
    let plan: Vec<Sine> =
        [1.0, 2.0, 3.0, 4.0, 5.0].iter().flat_map(|f| [0.01, 0.02, 0.03, 0.04, 0.05].map(|a| Sine { frequency: *f, amplitude: a })).collect();
    let run = |s: &Sine, rtol: f64, method: &'static Tableau| {
        let opts = RunOptions { rtol, atol: rtol, method, step_budget: 100_000_000 };
        simulate(&unit, s, &s.sample_times(5, 720), &opts).expect("the plan runs")
    };
    let reference: Vec<Vec<f64>> = plan.iter().map(|s| run(s, 1e-11, &RODAS4).force).collect();
    let mut rows = Vec::new();
    for method in [&RODAS4, &RODAS4P] {
        for rtol in [1e-5, 3e-6, 1.5e-6, 1e-6, 3e-7, 1e-7] {
            let (mut steps, mut worst) = (0, 0.0_f64);
            for (s, r) in plan.iter().zip(&reference) {
                let trace = run(s, rtol, method);
                steps += trace.stats.accepted_steps + trace.stats.rejected_steps;
                worst = trace.force.iter().zip(r).fold(worst, |m, (a, b)| m.max((a - b).abs()));
            }
            let _ = plan[0].describe();
            rows.push(format!("{{\"method\": \"{}\", \"rtol\": {rtol:e}, \"steps\": {steps}, \"max_force_error_N\": {worst:.4}}}", method.name));
        }
    }
    println!("[{}]", rows.join(", "));
}
