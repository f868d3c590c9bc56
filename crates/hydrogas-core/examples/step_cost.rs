//! Measures one paper-model solve and what its steps are made of: the time
//! per step against the time of its own right-hand sides, Jacobians and
//! linear algebra, so the integrator's overhead shows. Prints one JSON line.
//!
//! cargo run --release --example step_cost -- [frequency] [amplitude] [rtol]

use hydrogas_core::excitation::{Excitation, Sine};
use hydrogas_core::params::PaperParameters;
use hydrogas_core::simulate::{simulate, RunOptions};
use hydrogas_core::solver::{samples, solve, Lu, OdeSystem, SolverOptions};
use hydrogas_core::unit::{Model, PaperSystem, PaperUnit};
use std::hint::black_box;
use std::time::Instant;

/// Best of `repeat` timings of `f`, in seconds.
fn best_of(repeat: usize, mut f: impl FnMut()) -> f64 {
    (0..repeat)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().expect("numbers")).collect();
    let sine = Sine { frequency: *args.first().unwrap_or(&2.0), amplitude: *args.get(1).unwrap_or(&0.025) };
    let opts = RunOptions { rtol: *args.get(2).unwrap_or(&1e-6), atol: *args.get(2).unwrap_or(&1e-6), ..Default::default() };
    let unit = PaperUnit::new(PaperParameters::bmr());
    let times = sine.sample_times(5, 720);
    let trace = simulate(&unit, &sine, &times, &opts).unwrap();
    let solve_s = best_of(30, || {
        black_box(simulate(&unit, &sine, &times, &opts).unwrap());
    });

    // The stepping alone: one sample at the end, so no output work at all.
    let sys = PaperSystem::new(&unit, &sine);
    let atol: [f64; 4] = unit.absolute_tolerances(&sine, opts.atol, opts.rtol).try_into().expect("four states");
    let solver_opts = SolverOptions { rtol: opts.rtol, ..Default::default() };
    let steps_only_s = best_of(30, || {
        black_box(solve(&sys, 0.0, unit.initial_state(), &atol, &times[times.len() - 1..], &solver_opts, samples(|_, _, y| {
            black_box(y);
        })))
        .unwrap();
    });
    let mut count = 0.0;
    let static_s = best_of(20, || {
        for s in &trace.displacement {
            count += black_box(unit.static_force(*s));
        }
    }) / times.len() as f64;
    black_box(count);

    // The parts, each timed over many calls on states of the real trajectory.
    let states: Vec<(f64, [f64; 4])> =
        (0..times.len()).map(|i| (times[i], [trace.p1[i], trace.p2[i], trace.x_float[i], trace.v_float[i]])).collect();
    let n = states.len() as f64;
    let mut dy = [0.0; 4];
    let rhs_s = best_of(20, || {
        for (t, y) in &states {
            sys.rhs(*t, black_box(y), &mut dy);
            black_box(&dy);
        }
    }) / n;
    let mut jac = [[0.0; 4]; 4];
    let jac_s = best_of(20, || {
        for (t, y) in &states {
            sys.jacobian(*t, black_box(y), &mut jac);
            let f = dy;
            sys.time_derivative(*t, y, &f, &mut dy);
            black_box((&jac, &dy));
        }
    }) / n;
    let mut lus = Vec::with_capacity(states.len());
    let lu_s = best_of(20, || {
        lus.clear();
        for (t, y) in &states {
            sys.jacobian(*t, y, &mut jac);
            let mut m = jac;
            for (i, row) in m.iter_mut().enumerate() {
                for v in row.iter_mut() {
                    *v = -*v;
                }
                row[i] += 4000.0;
            }
            lus.push(Lu::factor(black_box(m)).unwrap());
        }
    }) / n
        - jac_s;
    let solve_lin_s = best_of(20, || {
        for lu in &lus {
            let mut b = black_box([1.0, 2.0, 3.0, 4.0]);
            lu.solve(&mut b);
            black_box(b);
        }
    }) / n;
    let st = trace.stats;
    let steps = (st.accepted_steps + st.rejected_steps) as f64;
    let parts = st.rhs_evals as f64 * rhs_s
        + st.jacobian_evals as f64 * jac_s
        + st.decompositions as f64 * lu_s
        + st.linear_solves as f64 * solve_lin_s;
    let _ = sine.describe();
    println!(
        "{{\"frequency\": {}, \"amplitude\": {}, \"rtol\": {}, \"seconds\": {solve_s:.6e}, \"accepted_steps\": {}, \"rejected_steps\": {}, \
         \"rhs_evals\": {}, \"jacobian_evals\": {}, \"ns_per_step\": {:.1}, \"ns_rhs\": {:.1}, \"ns_jacobian\": {:.1}, \"ns_lu\": {:.1}, \
         \"ns_solve\": {:.1}, \"parts_seconds\": {parts:.6e}, \"steps_only_seconds\": {steps_only_s:.6e}, \"ns_static_force\": {:.1}, \"overhead_ratio\": {:.3}}}",
        sine.frequency,
        sine.amplitude,
        opts.rtol,
        st.accepted_steps,
        st.rejected_steps,
        st.rhs_evals,
        st.jacobian_evals,
        solve_s / steps * 1e9,
        rhs_s * 1e9,
        jac_s * 1e9,
        lu_s * 1e9,
        solve_lin_s * 1e9,
        static_s * 1e9,
        steps_only_s / parts
    );
}
