//! Measures real-gas nitrogen's pressure at `(rho, T)`: the tiled table the
//! units run on against the exact equation of state. Prints one JSON line.
//!
//! cargo run --release --example nitrogen_cost

use hydrogas_core::components::{nitrogen, nitrogen_table};
use std::hint::black_box;
use std::time::Instant;

fn ns_per_call(points: &[(f64, f64)], f: impl Fn(f64, f64) -> f64) -> f64 {
    let best = (0..5)
        .map(|_| {
            let t = Instant::now();
            let mut sum = 0.0;
            for &(rho, temp) in points {
                sum += f(black_box(rho), black_box(temp));
            }
            black_box(sum);
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    best / points.len() as f64 * 1e9
}

fn main() {
    // First entries into 40 tiles no run has touched yet: what building one costs.
    let fresh: Vec<(f64, f64)> = (0..40).map(|k| (505.0 + 10.0 * (k % 8) as f64, 605.0 + 10.0 * (k / 8) as f64)).collect();
    let start = Instant::now();
    for &(rho, t) in &fresh {
        black_box(nitrogen_table::pressure(rho, t));
    }
    let tile_us = start.elapsed().as_secs_f64() / fresh.len() as f64 * 1e6;
    // A run's states: a narrow band of the plane, as one unit's gas moves over it.
    let points: Vec<(f64, f64)> = (0..200_000).map(|k| {
        let phase = k as f64 * 1e-3;
        (115.0 + 20.0 * phase.sin(), 293.0 + 15.0 * (phase + 0.3).sin())
    }).collect();
    let table = ns_per_call(&points, nitrogen_table::pressure);
    let exact = ns_per_call(&points[..20_000], nitrogen::pressure);
    println!("{{\"table_ns\": {table:.2}, \"exact_ns\": {exact:.2}, \"tile_build_us\": {tile_us:.1}}}");
}
