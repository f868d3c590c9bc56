//! Measures vehicle rides on an ISO 8608 road: the quarter vehicle on the
//! BMR unit, and pitch-plane vehicles of several stations, each its time,
//! steps and cost of a step (CPU time of the thread, best of 3). Prints one JSON line a run.
//!
//! A count `q` or `p` is the built-in `bmr-quarter` or `bmr-pitch` (python/hydrogas/data/vehicles/,
//! their numbers restated here: six trailing-arm stations for the pitch plane).
//!
//! cargo run --release --example vehicle_cost -- [stations|q|p,...] [rtol] [atol] [seconds] [class] [linear|all] [columns] [method] [repeat]
//!
//! `columns`: the ride's columns to record, comma-separated (all by default, or `all`; benchmarks/vehicle.py
//! asks `hull_heave_acc,wheel_travel_0,unit_force_0,tyre_force_0` of the quarter vehicle).
//! `method`: the integrator (RODAS4, RODAS4P or a 4-stage one: RODAS3, ROS34PW2, ROS3PRL2; the
//! rides' default unless given); `repeat`: how many runs to take the best of (3).

use hydrogas_core::params::PaperParameters;
use hydrogas_core::road::{class_gd0, Iso8608};
use hydrogas_core::solver::{RODAS3, RODAS4, RODAS4P, ROS34PW2, ROS3PRL2};
use hydrogas_core::unit::{AnyUnit, PaperUnit};
use hydrogas_core::vehicle::{ride_keeping, Hull, Mounting, RideOptions, Station, Stop, Suspension, Vehicle};
use std::time::Instant;

const G: f64 = 9.81;

/// This thread's CPU time (s), from the kernel's scheduler statistics: on a
/// shared, loaded machine the wall clock measures the other jobs too.
pub fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse::<f64>().ok()))
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

fn suspension(linear: bool) -> Suspension {
    if linear {
        Suspension::Linear { stiffness: 2.5e5, damping: 4e3, static_force: -50_280.0 }
    } else {
        Suspension::Unit(AnyUnit::Paper(PaperUnit::new(PaperParameters::bmr())))
    }
}

fn station(i: usize, x: f64, linear: bool, mounting: Mounting) -> Station {
    let stop = |travel| Some(Stop { travel, stiffness: 5e6, damping: 2e6 });
    Station::new(&format!("stations[{i}]"), format!("s{i}"), x, suspension(linear), mounting, 120.0, 1.2e6, 800.0, stop(0.15), stop(0.15)).unwrap()
}

/// One station (a quarter vehicle) or `n` along a hull of 5 t a station.
fn vehicle(n: usize, linear: bool) -> Vehicle {
    if n == 1 {
        let hull = Hull { mass: 50_280.0 / G, pitch_inertia: 0.0, seat_x: 0.0 };
        return Vehicle::new("quarter".into(), G, hull, vec![station(0, 0.0, linear, Mounting::Direct)]).unwrap();
    }
    let length = 4.0;
    let stations = (0..n).map(|i| station(i, length / 2.0 - length * i as f64 / (n - 1) as f64, linear, Mounting::Direct)).collect();
    let m = 50_000.0 / G * n as f64;
    let hull = Hull { mass: m, pitch_inertia: m * 1.6, seat_x: 1.2 };
    Vehicle::new(format!("pitch-{n}"), G, hull, stations).unwrap()
}

/// `bmr-quarter` (`pitch` false) or `bmr-pitch` as their vehicle files give them.
pub fn built_in(pitch: bool) -> Vehicle {
    let stop = Some(Stop { travel: 0.15, stiffness: 5e6, damping: 2e6 });
    let unit = || Suspension::Unit(AnyUnit::Paper(PaperUnit::new(PaperParameters::bmr())));
    if !pitch {
        let st = Station::new("stations[0]", "1".into(), 0.0, unit(), Mounting::Direct, 250.0, 1.0e6, 1500.0, stop, stop).unwrap();
        return Vehicle::new("bmr-quarter".into(), G, Hull { mass: 5125.40, pitch_inertia: 0.0, seat_x: 0.0 }, vec![st]).unwrap();
    }
    let arm = Mounting::TrailingArm { arm_length: 0.5, arm_angle: 20f64.to_radians(), hull_point: [-0.35, 0.35], arm_point: 0.3 };
    let stations = [0.9, 1.85, 2.8, 3.75, 4.7, 5.65]
        .iter()
        .enumerate()
        .map(|(i, pos)| Station::new(&format!("stations[{i}]"), format!("{}", i + 1), 3.275 - pos, unit(), arm, 250.0, 1.0e6, 1500.0, stop, stop).unwrap())
        .collect();
    Vehicle::new("bmr-pitch".into(), G, Hull { mass: 19245.22, pitch_inertia: 73180.0, seat_x: 2.075 }, stations).unwrap()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let counts: Vec<String> = args.first().map_or(vec!["1".into()], |a| a.split(',').map(String::from).collect());
    let num = |i: usize, d: f64| args.get(i).map_or(d, |a| a.parse().unwrap());
    let defaults = RideOptions::default();
    let method = args.get(7).map_or(defaults.method, |name| {
        [&RODAS4, &RODAS4P, &RODAS3, &ROS34PW2, &ROS3PRL2].into_iter().find(|m| m.name.eq_ignore_ascii_case(name)).expect("a method's name")
    });
    let repeat = num(8, 3.0) as usize;
    let opts = RideOptions { rtol: num(1, defaults.rtol), atol: num(2, defaults.atol), method, ..defaults };
    let seconds = num(3, 120.0);
    let class = args.get(4).cloned().unwrap_or_else(|| "D".into());
    let linear = args.get(5).is_some_and(|a| a == "linear");
    let keep: Option<Vec<String>> = args.get(6).filter(|a| *a != "all").map(|a| a.split(',').map(String::from).collect());
    let speed = 30.0 / 3.6;
    let road = Iso8608::new(class_gd0(&class).unwrap(), 0.011, 2.83, 1, speed * seconds + 10.0).unwrap();
    let times: Vec<f64> = (0..=(seconds * 200.0) as usize).map(|k| k as f64 / 200.0).collect();
    for which in counts {
        let v = match which.as_str() {
            "q" => built_in(false),
            "p" => built_in(true),
            n => vehicle(n.parse().unwrap(), linear),
        };
        let n = v.stations.len();
        let (mut best, mut wall) = (f64::INFINITY, f64::INFINITY);
        let mut stats = None;
        for _ in 0..repeat {
            let (t, c) = (Instant::now(), cpu_seconds());
            let r = ride_keeping(&v, &road, speed, &times, &opts, keep.as_deref()).unwrap();
            best = best.min(cpu_seconds() - c);
            wall = wall.min(t.elapsed().as_secs_f64());
            stats = Some(r.stats);
        }
        let s = stats.unwrap();
        let steps = s.accepted_steps + s.rejected_steps;
        println!(
            "{{\"vehicle\": \"{}\", \"method\": \"{}\", \"stations\": {n}, \"rtol\": {}, \"atol\": {}, \"seconds_ride\": {seconds}, \"cpu_seconds\": {best:.4}, \"wall_seconds\": {wall:.4}, \"accepted_steps\": {}, \"rejected_steps\": {}, \"us_per_step\": {:.3}, \"us_per_step_station\": {:.3}}}",
            v.name, opts.method.name, opts.rtol, opts.atol, s.accepted_steps, s.rejected_steps, best / steps as f64 * 1e6, best / steps as f64 * 1e6 / n as f64
        );
    }
}
