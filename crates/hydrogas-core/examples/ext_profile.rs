use hydrogas_core::excitation::Sine;
use hydrogas_core::simulate::{simulate, RunOptions};
use hydrogas_core::unit::{AnyUnit, Model};
use std::collections::BTreeMap;
use std::time::Instant;
fn main() {
    let text = std::fs::read_to_string("/tmp/prof/ext_values.txt").unwrap();
    let values: BTreeMap<String, f64> = text.lines().map(|l| { let mut it = l.split_whitespace(); (it.next().unwrap().to_string(), it.next().unwrap().parse().unwrap()) }).collect();
    let model = std::env::args().nth(1).unwrap_or("extended".into());
    let unit = AnyUnit::build(&values, &model, "polytropic").unwrap();
    let unit: &dyn Model = match &unit { AnyUnit::Paper(u) => u, AnyUnit::Extended(u) => u.as_ref() };
    let opts = RunOptions::default();
    let plan: Vec<Sine> = [1.0, 2.0, 3.0, 4.0, 5.0].iter().flat_map(|f| [0.01, 0.02, 0.03, 0.04, 0.05].map(|a| Sine { frequency: *f, amplitude: a })).collect();
    let mut best = f64::INFINITY; let mut steps = 0;
    for _ in 0..10 { let t0 = Instant::now(); steps = 0;
        for s in &plan { let tr = simulate(unit, s, &s.sample_times(5, 720), &opts).unwrap(); steps += tr.stats.accepted_steps + tr.stats.rejected_steps; }
        best = best.min(t0.elapsed().as_secs_f64()); }
    println!("{model}: plan {:.2} ms, {steps} steps", best * 1e3);
}
