//! Work against precision of the ride integrators (docs/vehicle.md section 8.1): the built-in
//! `bmr-quarter` and `bmr-pitch` on ISO 8608 class D (seed 1), 1 km at 30 km/h (120 s, 200 Hz
//! samples), RODAS4 (the rides' default) and the implicit ESDIRK4 / ESDIRK3 or other Rosenbrock
//! methods (the 4-stage RODAS3, ROS34PW2, ROS3PRL2) at several `rtol`, each run's
//! error the largest and the r.m.s. difference of its hull acceleration (and seat acceleration)
//! from a RODAS4 run at `rtol` `reference` (1e-8 unless given; `atol` a hundredth of it), after
//! the first 2 s, over that signal's r.m.s.; CPU time of the thread, best of `repeat`. Prints one
//! JSON line a run (`python benchmarks/ride_methods.py` runs it and writes benchmarks/ride_methods.json).
//!
//! cargo run --release --example ride_methods -- [q|p,...] [seconds] [repeat] [rtols] [kappa] [reuse_below] [filter] [min_rate] [refresh] [ESDIRK4,ESDIRK3,ROS34PW2,...] [reference]

#[allow(dead_code)]
#[path = "vehicle_cost.rs"]
mod vehicle_cost;

use hydrogas_core::road::{class_gd0, Iso8608};
use hydrogas_core::solver::{Newton, Tableau, ESDIRK3, ESDIRK4, RODAS3, RODAS4, RODAS4P, ROS34PW2, ROS3PRL2};
use hydrogas_core::vehicle::{ride, RideOptions, RideResult};
use vehicle_cost::{built_in, cpu_seconds};

fn errors(run: &RideResult, reference: &RideResult, column: &str, skip: usize) -> (f64, f64) {
    let (a, b) = (&run.column(column).unwrap()[skip..], &reference.column(column).unwrap()[skip..]);
    let mean = b.iter().sum::<f64>() / b.len() as f64;
    let scale = (b.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / b.len() as f64).sqrt();
    let max = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let rms = (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / b.len() as f64).sqrt();
    (max / scale, rms / scale)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let which: Vec<String> = args.first().map_or(vec!["q".into(), "p".into()], |a| a.split(',').map(String::from).collect());
    let num = |i: usize, d: f64| args.get(i).map_or(d, |a| a.parse().unwrap());
    let seconds = num(1, 120.0);
    let repeat = num(2, 3.0) as usize;
    let rtols: Vec<f64> = args.get(3).map_or(vec![1e-3, 3e-4, 1e-4, 3e-5, 1e-5], |a| a.split(',').map(|v| v.parse().unwrap()).collect());
    let d = Newton::default();
    let newton = Newton { kappa: num(4, d.kappa), reuse_below: num(5, d.reuse_below), filter_error: args.get(6).map_or(d.filter_error, |a| a == "1"), min_rate: num(7, d.min_rate), refresh: num(8, d.refresh as f64) as usize, ..d };
    // Each integrator: RODAS4 first, then the named ones (an implicit one with its iterations' settings).
    let rosenbrock = |name: &str| -> Option<&'static Tableau> {
        [&RODAS4, &RODAS4P, &RODAS3, &ROS34PW2, &ROS3PRL2].into_iter().find(|m| m.name.eq_ignore_ascii_case(name))
    };
    let mut integrators = vec![(&RODAS4, None)];
    for m in args.get(9).map_or("ESDIRK4", |a| a.as_str()).split(',') {
        integrators.push(match rosenbrock(m) {
            Some(tab) => (tab, None),
            None => (&RODAS4, Some((if m.eq_ignore_ascii_case("esdirk3") { &ESDIRK3 } else { &ESDIRK4 }, newton))),
        });
    }
    let reference_rtol = num(10, 1e-8);
    let speed = 30.0 / 3.6;
    let road = Iso8608::new(class_gd0("D").unwrap(), 0.011, 2.83, 1, speed * seconds + 10.0).unwrap();
    let times: Vec<f64> = (0..=(seconds * 200.0) as usize).map(|k| k as f64 / 200.0).collect();
    let skip = 400;
    for w in which {
        let v = built_in(w == "p");
        let reference = ride(&v, &road, speed, &times, &RideOptions { rtol: reference_rtol, atol: reference_rtol * 1e-2, ..RideOptions::default() }).unwrap();
        for &rtol in &rtols {
            for &(method, implicit) in &integrators {
                let opts = RideOptions { rtol, method, implicit, ..RideOptions::default() };
                let mut best = f64::INFINITY;
                let mut run = None;
                for _ in 0..repeat {
                    let c = cpu_seconds();
                    let r = ride(&v, &road, speed, &times, &opts).unwrap();
                    best = best.min(cpu_seconds() - c);
                    run = Some(r);
                }
                let r = run.unwrap();
                let s = r.stats;
                let (hmax, hrms) = errors(&r, &reference, "hull_heave_acc", skip);
                let (smax, srms) = errors(&r, &reference, "seat_acc", skip);
                let name = implicit.map_or(opts.method.name, |(m, _)| m.name);
                println!(
                    "{{\"vehicle\": \"{}\", \"method\": \"{name}\", \"rtol\": {rtol:e}, \"cpu_s\": {best:.4}, \"steps\": {}, \"rejected\": {}, \"newton_iterations\": {}, \"newton_failures\": {}, \"jacobians\": {}, \"factorisations\": {}, \"rhs\": {}, \"hull_acc_err_max\": {hmax:.3e}, \"hull_acc_err_rms\": {hrms:.3e}, \"seat_acc_err_max\": {smax:.3e}, \"seat_acc_err_rms\": {srms:.3e}, \"kappa\": {}, \"reuse_below\": {}, \"filter\": {}, \"min_rate\": {}, \"refresh\": {}}}",
                    v.name, s.accepted_steps + s.rejected_steps, s.rejected_steps, s.newton_iterations, s.newton_failures, s.jacobian_evals, s.decompositions, s.rhs_evals,
                    newton.kappa, newton.reuse_below, newton.filter_error, newton.min_rate, newton.refresh
                );
            }
        }
    }
}
