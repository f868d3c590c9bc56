use super::*;
use crate::params::PaperParameters;
use crate::road::{Iso8608, Obstacle, Road, Sine};
use crate::unit::PaperUnit;

const G: f64 = 9.81;

fn bmr() -> Suspension {
    Suspension::Unit(AnyUnit::Paper(PaperUnit::new(PaperParameters::bmr())))
}

fn station(i: usize, x: f64, suspension: Suspension, mounting: Mounting) -> Station {
    let stop = |travel| Some(Stop { travel, stiffness: 5e6, damping: 2e6 });
    Station::new(&format!("stations[{i}]"), format!("s{i}"), x, suspension, mounting, 120.0, 1.2e6, 800.0, stop(0.12), stop(0.15)).unwrap()
}

/// A quarter vehicle whose hull share sets the BMR unit at about its static load.
fn quarter(suspension: Suspension) -> Vehicle {
    let hull = Hull { mass: 50_280.0 / G, pitch_inertia: 0.0, seat_x: 0.0 };
    Vehicle::new("quarter".into(), G, hull, vec![station(0, 0.0, suspension, Mounting::Direct)]).unwrap()
}

fn arm() -> Mounting {
    Mounting::TrailingArm { arm_length: 0.45, arm_angle: 0.35, hull_point: [-0.12, 0.42], arm_point: 0.3 }
}

/// Six stations along a hull, trailing arms, BMR units.
fn pitch_plane(n: usize, suspension: impl Fn() -> Suspension) -> Vehicle {
    let xs: Vec<f64> = (0..n).map(|i| 2.0 - 4.0 * i as f64 / (n - 1) as f64).collect();
    let stations = xs.iter().enumerate().map(|(i, x)| station(i, *x, suspension(), arm())).collect();
    let hull = Hull { mass: 2_500.0 * n as f64, pitch_inertia: 2_500.0 * n as f64 * 1.6, seat_x: 1.2 };
    Vehicle::new("pitch".into(), G, hull, stations).unwrap()
}

fn times(duration: f64, rate: f64) -> Vec<f64> {
    let n = (duration * rate).round() as usize;
    (0..=n).map(|k| k as f64 / rate).collect()
}

#[test]
fn static_equilibrium_carries_the_weight_on_the_tyres() {
    for v in [quarter(bmr()), pitch_plane(6, bmr), pitch_plane(3, || Suspension::Linear { stiffness: 2e5, damping: 3e3, static_force: -4e4 })] {
        let weight = (v.hull.mass + v.statics.stations.iter().map(|s| s.unsprung_mass).sum::<f64>()) * G;
        let tyres: f64 = v.statics.stations.iter().map(|s| s.tyre_force).sum();
        assert!((tyres / weight - 1.0).abs() < 1e-9, "{}: {tyres} vs {weight}", v.name);
        let moment: f64 = v.stations.iter().zip(&v.statics.stations).map(|(st, s)| st.x * s.wheel_force).sum();
        assert!(moment.abs() < 1e-9 * weight, "{moment}");
        for s in &v.statics.stations {
            // Each element at the stroke whose static force carries its wheel force.
            assert!((s.motion_ratio * s.force - s.wheel_force).abs() < 1e-9 * weight);
            assert!((s.tyre_force - s.wheel_force - s.unsprung_mass * G).abs() < 1e-9 * weight);
        }
    }
    // The quarter vehicle's unit carries the hull at mid-stroke, to the piston's weight share.
    let q = quarter(bmr());
    let s = &q.statics.stations[0];
    assert!(s.s.abs() < 1e-3, "{}", s.s);
    let unit = PaperUnit::new(PaperParameters::bmr());
    assert!((unit.static_force(s.s) - s.force).abs() < 1e-9 * s.force.abs());
}

#[test]
fn a_load_the_unit_cannot_carry_is_refused_naming_the_station() {
    // The BMR unit carries from 24.2 kN (fully extended, its rebound chamber empty) to 813 kN
    // (its gas nearly gone) held still: 100 t is beyond it, 1.5 t short of it.
    for (mass, words) in [(100_000.0, "more than"), (1_500.0, "less than")] {
        let hull = Hull { mass, pitch_inertia: 0.0, seat_x: 0.0 };
        let err = Vehicle::new("heavy".into(), G, hull, vec![station(0, 0.0, bmr(), Mounting::Direct)]).unwrap_err().to_string();
        assert!(err.contains("stations[0].suspension") && err.contains("cannot carry its static load within its stroke") && err.contains(words), "{err}");
    }
    // 40 t is carried, compressed (the old start from an extended unit put it on the wrong side).
    let hull = Hull { mass: 40_000.0, pitch_inertia: 0.0, seat_x: 0.0 };
    let v = Vehicle::new("heavy".into(), G, hull, vec![station(0, 0.0, bmr(), Mounting::Direct)]).unwrap();
    assert!(v.statics.stations[0].s < -0.2 && (v.statics.stations[0].wheel_force / (40_000.0 * G) - 1.0).abs() < 1e-12);
    // A pitch-plane hull whose CG lies far back: the front unit would have to top out.
    const SHIFT: f64 = 1.0;
    let mut v = pitch_plane(6, bmr);
    let stations = std::mem::take(&mut v.stations);
    let shifted: Vec<Station> = stations.into_iter().map(|mut s| { s.x += SHIFT; s }).collect();
    let err = Vehicle::new("tail-heavy".into(), G, Hull { mass: 30_000.0, ..v.hull }, shifted).unwrap_err().to_string();
    assert!(err.contains("stations[0].suspension") && err.contains("fully extended"), "{err}");
}

#[test]
fn a_hull_off_the_stations_centroid_settles_with_every_unit_within_its_stroke() {
    let mut v = pitch_plane(6, bmr);
    let stations: Vec<Station> = std::mem::take(&mut v.stations).into_iter().map(|mut s| { s.x += 0.5; s }).collect();
    let hull = Hull { mass: 30_000.0, ..v.hull };
    let v = Vehicle::new("nose-heavy".into(), G, hull, stations).unwrap();
    let weight = hull.mass * G;
    let (sum, moment): (f64, f64) = v.stations.iter().zip(&v.statics.stations).fold((0.0, 0.0), |(f, m), (st, s)| (f + s.wheel_force, m + st.x * s.wheel_force));
    assert!((sum / weight - 1.0).abs() < 1e-12 && moment.abs() < 1e-9 * weight, "{sum} {moment}");
    // The CG behind the stations' centroid: compressed at the back, less in front, every one inside its stroke.
    let s: Vec<f64> = v.statics.stations.iter().map(|s| s.s).collect();
    assert!(s.windows(2).all(|w| w[0] > w[1]) && s[5] > -0.2688 && s[0] < 0.1947, "{s:?}");
}

#[test]
fn standing_still_on_level_road_stays_at_equilibrium() {
    for v in [quarter(bmr()), pitch_plane(4, bmr)] {
        let r = ride(&v, &Sine::new(0.0, 5.0).unwrap(), 10.0, &times(2.0, 50.0), &RideOptions::default()).unwrap();
        for name in ["hull_heave", "wheel_0", "hull_heave_acc"] {
            let worst = r.column(name).unwrap().iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(worst < 1e-6, "{name}: {worst}");
        }
    }
}

#[test]
fn a_quarter_vehicle_rides_an_iso_road() {
    let v = quarter(bmr());
    let road = Iso8608::new(1024e-6, 0.011, 2.83, 1, 1000.0).unwrap();
    let t = std::time::Instant::now();
    let r = ride(&v, &road, 30.0 / 3.6, &times(20.0, 200.0), &RideOptions::default()).unwrap();
    eprintln!("20 s in {:?}: {:?}", t.elapsed(), r.stats);
    assert!(r.column("seat_acc").unwrap().iter().all(|a| a.is_finite()));
    assert!(r.invalid.is_none(), "{:?}", r.invalid);
}

#[test]
fn a_fast_bump_or_pothole_lifts_the_wheel_off_and_it_lands() {
    for kind in ["bump", "pothole"] {
    let v = quarter(bmr());
    let bump = Obstacle::new(kind, 0.1, Some(1.0), 5.0).unwrap();
    let r = ride(&v, &bump, 25.0, &times(2.0, 2000.0), &RideOptions::default()).unwrap();
    let contact = r.column("contact_0").unwrap();
    let tyre = r.column("tyre_force_0").unwrap();
    let wheel = r.column("wheel_0").unwrap();
    let road = r.column("road_0").unwrap();
    eprintln!("{kind}: tyre min {} max {}, wheel max {}, road max {}", tyre.iter().cloned().fold(f64::MAX, f64::min), tyre.iter().cloned().fold(0.0, f64::max), wheel.iter().cloned().fold(0.0, f64::max), road.iter().cloned().fold(0.0, f64::max));
    assert!(contact.iter().any(|c| *c == 0.0), "never left the ground");
    assert_eq!(*contact.last().unwrap(), 1.0);
    for (name, col) in &r.columns {
        assert!(col.iter().all(|x| x.is_finite() || name.starts_with('p')), "{name}");
    }
}
}

/// A pitch-plane vehicle of every kind of station: paper, extended (air,
/// stops) and thermal units, a linear element; trailing arms and direct mounting.
fn mixed() -> Vehicle {
    use crate::params::ExtendedParameters;
    use crate::unit::ExtendedUnit;
    use std::collections::BTreeMap;
    let mut rich: BTreeMap<String, f64> = PaperParameters::bmr().to_map();
    for (k, v) in [("oil.air_fraction", 0.01), ("end_stop.compression_travel", 0.01), ("end_stop.stiffness", 1e7), ("end_stop.damping", 1e6)] {
        rich.insert(k.to_string(), v);
    }
    let mut thermal = PaperParameters::bmr().to_map();
    thermal.insert("gas.time_constant".into(), 2.0);
    let sus = [
        bmr(),
        Suspension::Unit(AnyUnit::Extended(Box::new(ExtendedUnit::new(ExtendedParameters::from_map(&rich).unwrap())))),
        Suspension::Unit(AnyUnit::build(&thermal, "paper", "thermal").unwrap()),
        Suspension::Linear { stiffness: 2.5e5, damping: 4e3, static_force: -5e4 },
    ];
    let xs = [1.8, 0.6, -0.6, -1.8];
    let stations = sus
        .into_iter()
        .zip(xs)
        .enumerate()
        .map(|(i, (s, x))| station(i, x, s, if i % 2 == 0 { arm() } else { Mounting::Direct }))
        .collect();
    let hull = Hull { mass: 4.0 * 4_000.0, pitch_inertia: 4.0 * 4_000.0 * 1.5, seat_x: 1.0 };
    Vehicle::new("mixed".into(), G, hull, stations).unwrap()
}

/// The dense Jacobian assembled from the blocks.
fn dense(sys: &system::VehicleSystem, b: &system::Blocks) -> Vec<Vec<f64>> {
    let (n, nh) = (sys.dim, sys.nh);
    let mut j = vec![vec![0.0; n]; n];
    for r in 0..nh {
        for c in 0..nh {
            j[r][c] = b.hh[r * nh + c];
        }
    }
    for (i, &o) in sys.offsets.iter().enumerate() {
        let m = sys.block(i);
        for r in 0..m {
            for c in 0..m {
                j[o + r][o + c] = b.ss[i][r * m + c];
            }
            for c in 0..nh {
                j[o + r][c] = b.sh[i][r * nh + c];
                j[c][o + r] = b.hs[i][c * m + r];
            }
        }
    }
    j
}

/// States off equilibrium: bodies moving, wheels in bump (some on their stops), units off their static state.
fn disturbed(sys: &system::VehicleSystem) -> Vec<f64> {
    let mut y = sys.initial_state();
    let v = sys.vehicle;
    (y[0], y[1], y[2], y[3]) = (0.01, 0.004, -0.2, 0.05);
    for (i, st) in v.stations.iter().enumerate() {
        let o = sys.offsets[i];
        y[o] = [0.02, 0.145, -0.01, -0.16][i];
        y[o + 1] = [0.3, -0.4, 0.7, 0.1][i];
        if let Suspension::Unit(u) = &st.suspension {
            let tol = u.driven().tolerances(1e-3, 0.0);
            for k in 0..tol.len() {
                y[o + 2 + k] += tol[k] * (1.0 + 0.3 * k as f64);
            }
        }
    }
    y
}

#[test]
fn the_vehicle_jacobian_matches_finite_differences() {
    use crate::solver::Rosenbrock;
    let v = mixed();
    let road = Iso8608::new(1024e-6, 0.011, 2.83, 5, 200.0).unwrap();
    let sys = system::VehicleSystem::new(&v, &road, 10.0);
    let y = disturbed(&sys);
    let t = 1.37;
    let mut blocks = sys.new_jacobian();
    sys.jacobian(t, &y, &mut blocks);
    let j = dense(&sys, &blocks);
    let n = sys.dim;
    let mut scale = vec![1e-7; n];
    for (i, st) in v.stations.iter().enumerate() {
        if let Suspension::Unit(u) = &st.suspension {
            let o = sys.offsets[i] + 2;
            for (k, tol) in u.driven().tolerances(1e-6, 0.0).iter().enumerate() {
                scale[o + k] = tol.max(1e-12);
            }
        }
    }
    let f = |y: &Vec<f64>, t: f64| {
        let mut d = vec![0.0; n];
        sys.rhs(t, y, &mut d);
        d
    };
    let base = f(&y, t);
    for c in 0..n {
        let h = scale[c];
        let (mut yp, mut ym) = (y.clone(), y.clone());
        yp[c] += h;
        ym[c] -= h;
        let (fp, fm) = (f(&yp, t), f(&ym, t));
        for r in 0..n {
            let fd = (fp[r] - fm[r]) / (2.0 * h);
            let tol = 1e-4 * fd.abs().max(j[r][c].abs()) + 1e-11 * base[r].abs().max(1.0) / h;
            assert!((fd - j[r][c]).abs() <= tol, "J[{r}][{c}]: {} vs {fd}", j[r][c]);
        }
    }
    // f_t: the road under each wheel.
    let mut d = vec![0.0; n];
    sys.time_derivative(t, &y, &base, &mut d);
    let h = 1e-6;
    let (fp, fm) = (f(&y, t + h), f(&y, t - h));
    for r in 0..n {
        let fd = (fp[r] - fm[r]) / (2.0 * h);
        assert!((fd - d[r]).abs() <= 1e-4 * fd.abs().max(d[r].abs()) + 1e-8 * base[r].abs().max(1.0), "f_t[{r}]: {} vs {fd}", d[r]);
    }
    // The block elimination solves the stage matrix as a dense LU does.
    let diag = 437.0;
    let mut lu = sys.new_factor();
    assert!(sys.factor(&blocks, diag, &mut lu));
    let mut m: Vec<f64> = Vec::with_capacity(n * n);
    for r in 0..n {
        for c in 0..n {
            m.push(if r == c { diag } else { 0.0 } - j[r][c]);
        }
    }
    let rhs: Vec<f64> = (0..n).map(|k| (k as f64 * 0.77).sin()).collect();
    let mut x = rhs.clone();
    sys.solve_factored(&lu, &mut x);
    let mut x_dense = rhs.clone();
    crate::solver::DenseLu::factor(m.clone(), n).unwrap().solve(&mut x_dense);
    for k in 0..n {
        // Residual of the block solution in the dense system.
        let res: f64 = (0..n).map(|c| m[k * n + c] * x[c]).sum::<f64>() - rhs[k];
        let row: f64 = (0..n).map(|c| (m[k * n + c] * x[c]).abs()).sum::<f64>();
        assert!(res.abs() <= 1e-10 * row.max(1.0), "row {k}: residual {res}");
    }
}

/// `Z_b / H` and `Z_w / H` of the linear quarter vehicle at `omega` (rad/s).
fn quarter_response(m_s: f64, m_u: f64, k: f64, c: f64, kt: f64, ct: f64, omega: f64) -> (num::C, num::C) {
    use num::C;
    let s = C(0.0, omega);
    let (ks, kt_s) = (C(k, 0.0) + C(c, 0.0) * s, C(kt, 0.0) + C(ct, 0.0) * s);
    let a = C(m_s, 0.0) * s * s + ks;
    let b = C(m_u, 0.0) * s * s + ks + kt_s;
    let d = a * b - ks * ks;
    (ks * kt_s / d, a * kt_s / d)
}

/// Complex numbers for the transfer functions (a few lines, not a crate).
mod num {
    #[derive(Clone, Copy, Debug)]
    pub struct C(pub f64, pub f64);
    impl std::ops::Add for C {
        type Output = C;
        fn add(self, o: C) -> C {
            C(self.0 + o.0, self.1 + o.1)
        }
    }
    impl std::ops::Sub for C {
        type Output = C;
        fn sub(self, o: C) -> C {
            C(self.0 - o.0, self.1 - o.1)
        }
    }
    impl std::ops::Mul for C {
        type Output = C;
        fn mul(self, o: C) -> C {
            C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
        }
    }
    impl std::ops::Div for C {
        type Output = C;
        fn div(self, o: C) -> C {
            let n = o.0 * o.0 + o.1 * o.1;
            C((self.0 * o.0 + self.1 * o.1) / n, (self.1 * o.0 - self.0 * o.1) / n)
        }
    }
    impl C {
        pub fn abs2(self) -> f64 {
            self.0 * self.0 + self.1 * self.1
        }
    }
}

const LIN_K: f64 = 2.5e5;
const LIN_C: f64 = 8e3;

/// The quarter vehicle on a linear spring and damper, no stops.
fn linear_quarter() -> Vehicle {
    let sus = Suspension::Linear { stiffness: LIN_K, damping: LIN_C, static_force: -50_280.0 };
    let st = Station::new("stations[0]", "q".into(), 0.0, sus, Mounting::Direct, 120.0, 1.2e6, 800.0, None, None).unwrap();
    Vehicle::new("linear".into(), G, Hull { mass: 50_280.0 / G, pitch_inertia: 0.0, seat_x: 0.0 }, vec![st]).unwrap()
}

/// The least-squares amplitude at `omega` of the samples `y` at `t` from `from` (s) on.
fn steady_amplitude(y: &[f64], t: &[f64], omega: f64, from: f64) -> f64 {
    let (mut sc, mut ss, mut cc, mut sy, mut cy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (k, &tk) in t.iter().enumerate().filter(|(_, tk)| **tk >= from) {
        let (s, c) = (omega * tk).sin_cos();
        ss += s * s;
        cc += c * c;
        sc += s * c;
        sy += s * y[k];
        cy += c * y[k];
    }
    let det = ss * cc - sc * sc;
    let (a, b) = ((sy * cc - cy * sc) / det, (cy * ss - sy * sc) / det);
    (a * a + b * b).sqrt()
}

#[test]
fn a_linear_quarter_vehicle_on_a_sine_road_follows_the_transfer_function() {
    let v = linear_quarter();
    let (ms, mu) = (v.hull.mass, v.statics.stations[0].unsprung_mass);
    let speed = 10.0;
    for wavelength in [8.0, 2.5, 0.8] {
        let amplitude = 0.005;
        let road = Sine::new(amplitude, wavelength).unwrap();
        let omega = 2.0 * std::f64::consts::PI * speed / wavelength;
        let t = times(12.0, 400.0);
        let opts = RideOptions { rtol: 1e-7, atol: 1e-9, ..RideOptions::default() };
        let r = ride(&v, &road, speed, &t, &opts).unwrap();
        // Least-squares amplitude at omega over the last 4 s (the transient has died).
        let amp = |name: &str| steady_amplitude(r.column(name).unwrap(), &t, omega, 8.0);
        let (hb, hw) = quarter_response(ms, mu, LIN_K, LIN_C, 1.2e6, 800.0, omega);
        let acc = omega * omega * hb.abs2().sqrt() * amplitude;
        let travel = (hw - hb).abs2().sqrt() * amplitude;
        let (got_acc, got_travel) = (amp("hull_heave_acc"), amp("wheel_travel_0"));
        assert!((got_acc / acc - 1.0).abs() < 5e-3, "{wavelength} m: acceleration {got_acc} vs {acc}");
        assert!((got_travel / travel - 1.0).abs() < 5e-3, "{wavelength} m: travel {got_travel} vs {travel}");
        assert!(r.column("contact_0").unwrap().iter().all(|c| *c == 1.0));
    }
}

#[test]
fn the_contact_patch_filter_is_the_moving_average_s_closed_form() {
    // A moving average over L passes sin(2 pi d / a) as sinc(pi L / a) sin(2 pi d / a), unshifted.
    for (a, l) in [(0.8, 0.3), (2.5, 0.3), (0.35, 0.3), (0.5, 0.5), (4.0, 0.1)] {
        let road = Sine::new(0.01, a).unwrap();
        let x = std::f64::consts::PI * l / a;
        let gain = x.sin() / x;
        let k = 2.0 * std::f64::consts::PI / a;
        for d in [l, 1.0, 2.37, 7.9] {
            let p = crate::road::averaged(&road, d, l);
            let (sn, cs) = (k * d).sin_cos();
            assert!((p.h - 0.01 * gain * sn).abs() < 1e-13, "{a} {l} {d}: {} vs {}", p.h, 0.01 * gain * sn);
            assert!((p.slope - 0.01 * gain * k * cs).abs() < 1e-12, "{a} {l} {d}");
            assert!((p.curvature + 0.01 * gain * k * k * sn).abs() < 1e-10, "{a} {l} {d}");
        }
    }
    // A wave whose length is the patch's passes not at all; no patch is the point contact.
    let p = crate::road::averaged(&Sine::new(0.01, 0.3).unwrap(), 3.1, 0.3);
    assert!(p.h.abs() < 1e-15 && p.slope.abs() < 1e-12);
    assert_eq!(crate::road::averaged(&Sine::new(0.01, 0.3).unwrap(), 3.1, 0.0), Sine::new(0.01, 0.3).unwrap().at(3.1));
}

#[test]
fn a_quarter_vehicle_whose_tyre_averages_the_road_follows_the_attenuated_transfer_function() {
    let v0 = linear_quarter();
    let length = 0.3;
    let stations = vec![v0.stations[0].clone().with_contact_length("stations[0]", length).unwrap()];
    let v = Vehicle::new("patch".into(), G, v0.hull, stations).unwrap();
    let (ms, mu) = (v.hull.mass, v.statics.stations[0].unsprung_mass);
    let speed = 10.0;
    for wavelength in [2.5, 0.8, 0.5] {
        let amplitude = 0.005;
        let road = Sine::new(amplitude, wavelength).unwrap();
        let omega = 2.0 * std::f64::consts::PI * speed / wavelength;
        let x = std::f64::consts::PI * length / wavelength;
        let gain = x.sin() / x;
        let t = times(12.0, 400.0);
        let r = ride(&v, &road, speed, &t, &RideOptions { rtol: 1e-7, atol: 1e-9, ..RideOptions::default() }).unwrap();
        let amp = |name: &str| steady_amplitude(r.column(name).unwrap(), &t, omega, 8.0);
        let (hb, hw) = quarter_response(ms, mu, LIN_K, LIN_C, 1.2e6, 800.0, omega);
        let acc = omega * omega * hb.abs2().sqrt() * amplitude * gain;
        let travel = (hw - hb).abs2().sqrt() * amplitude * gain;
        let (got_acc, got_travel, got_road) = (amp("hull_heave_acc"), amp("wheel_travel_0"), amp("road_0"));
        eprintln!("{wavelength} m: gain {gain:.4}, acceleration {got_acc} vs {acc}, travel {got_travel} vs {travel}");
        assert!((got_road / (amplitude * gain) - 1.0).abs() < 1e-6, "{wavelength} m: the road under the tyre {got_road}");
        assert!((got_acc / acc - 1.0).abs() < 5e-3, "{wavelength} m: acceleration {got_acc} vs {acc}");
        assert!((got_travel / travel - 1.0).abs() < 5e-3, "{wavelength} m: travel {got_travel} vs {travel}");
    }
    assert!(v0.stations[0].clone().with_contact_length("stations[0]", -0.1).unwrap_err().to_string().contains("stations[0].tyre_contact_length"));
}

#[test]
fn a_linear_quarter_vehicle_on_an_iso_road_has_the_closed_form_rms() {
    let v = linear_quarter();
    let (ms, mu) = (v.hull.mass, v.statics.stations[0].unsprung_mass);
    let speed = 10.0;
    let duration = 100.0;
    let (n_min, n_max) = (0.011, 2.83);
    let gd0 = crate::road::class_gd0("C").unwrap();
    let road = Iso8608::new(gd0, n_min, n_max, 11, speed * duration).unwrap();
    let t = times(duration, 200.0);
    let r = ride(&v, &road, speed, &t, &RideOptions { rtol: 1e-6, atol: 1e-8, ..RideOptions::default() }).unwrap();
    let skip = 10.0; // the fade-in and the start's transient
    let rms = |name: &str| {
        let y: Vec<f64> = r.column(name).unwrap().iter().zip(&t).filter(|(_, tk)| **tk >= skip).map(|(y, _)| *y).collect();
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / y.len() as f64).sqrt()
    };
    // Closed form: int |H(f)|^2 G(f) df with the temporal PSD G(f) = G_d(f / v) / v over the band (midpoint rule, fine in log n).
    let (mut acc2, mut travel2) = (0.0, 0.0);
    let steps = 20_000;
    let ratio = (n_max / n_min).ln() / steps as f64;
    for k in 0..steps {
        let (lo, hi) = (n_min * (k as f64 * ratio).exp(), n_min * ((k + 1) as f64 * ratio).exp());
        let n = (lo * hi).sqrt();
        let g = gd0 * (n / 0.1).powi(-2) * (hi - lo);
        let omega = 2.0 * std::f64::consts::PI * n * speed;
        let (hb, hw) = quarter_response(ms, mu, LIN_K, LIN_C, 1.2e6, 800.0, omega);
        acc2 += omega.powi(4) * hb.abs2() * g;
        travel2 += (hw - hb).abs2() * g;
    }
    let (acc, travel) = (acc2.sqrt(), travel2.sqrt());
    let (got_acc, got_travel) = (rms("hull_heave_acc"), rms("wheel_travel_0"));
    eprintln!("acc {got_acc} vs {acc}, travel {got_travel} vs {travel}");
    assert!((got_acc / acc - 1.0).abs() < 0.03, "acceleration {got_acc} vs {acc}");
    assert!((got_travel / travel - 1.0).abs() < 0.03, "travel {got_travel} vs {travel}");
}

#[test]
fn the_road_s_work_is_the_dissipation_and_the_change_of_stored_energy() {
    // Linear elements through trailing arms, stops in contact, a wheel leaving the ground.
    let stations = (0..3)
        .map(|i| {
            let sus = Suspension::Linear { stiffness: 3e5, damping: 5e3, static_force: -2.4e4 };
            let stop = |travel| Some(Stop { travel, stiffness: 2e6, damping: 5e5 });
            Station::new(&format!("stations[{i}]"), format!("s{i}"), [1.5, 0.0, -1.5][i], sus, arm(), 90.0, 8e5, 600.0, stop(0.04), stop(0.05)).unwrap()
        })
        .collect();
    let v = Vehicle::new("energy".into(), G, Hull { mass: 4_500.0, pitch_inertia: 6_000.0, seat_x: 1.0 }, stations).unwrap();
    let bump = Obstacle::new("bump", 0.12, Some(1.2), 3.0).unwrap();
    let t = times(2.0, 20_000.0);
    let r = ride(&v, &bump, 12.0, &t, &RideOptions { rtol: 1e-8, atol: 1e-10, ..RideOptions::default() }).unwrap();
    let integral = |name: &str| {
        let y = r.column(name).unwrap();
        (1..t.len()).map(|k| 0.5 * (y[k] + y[k - 1]) * (t[k] - t[k - 1])).sum::<f64>()
    };
    let (mut road, mut lost) = (0.0, 0.0);
    for i in 0..3 {
        road += integral(&format!("road_power_{i}"));
        for what in ["tyre_power", "stop_power", "unit_power"] {
            lost += integral(&format!("{what}_{i}"));
        }
    }
    let e = r.column("energy_stored").unwrap();
    let stored = e[e.len() - 1] - e[0];
    let contacts: f64 = (0..3).map(|i| r.column(&format!("contact_{i}")).unwrap().iter().filter(|c| **c == 0.0).count() as f64).sum();
    let stops: usize = (0..3).map(|i| r.column(&format!("stop_force_{i}")).unwrap().iter().filter(|f| **f != 0.0).count()).sum();
    assert!(contacts > 0.0 && stops > 0, "the run must lift off ({contacts}) and touch a stop ({stops})");
    let balance = road - lost - stored;
    eprintln!("energy: road {road} J, dissipated {lost} J, stored {stored} J, off by {balance} J");
    assert!(balance.abs() < 1e-3 * lost, "road {road} J, dissipated {lost} J, stored {stored} J: off by {balance} J");
}

/// `(road's work, losses, the paper model's mass error, change of stored energy)` over a ride (J),
/// the powers integrated by the trapezoid rule over the samples.
fn energy_balance(r: &RideResult, t: &[f64], stations: usize) -> (f64, f64, f64, f64) {
    let integral = |name: &str| {
        let y = r.column(name).unwrap();
        (1..t.len()).map(|k| 0.5 * (y[k] + y[k - 1]) * (t[k] - t[k - 1])).sum::<f64>()
    };
    let (mut road, mut lost, mut error) = (0.0, 0.0, 0.0);
    for i in 0..stations {
        road += integral(&format!("road_power_{i}"));
        for what in ["tyre_power", "stop_power", "unit_power"] {
            lost += integral(&format!("{what}_{i}"));
        }
        error += integral(&format!("unit_mass_error_power_{i}"));
    }
    let e = r.column("energy_stored").unwrap();
    (road, lost, error, e[e.len() - 1] - e[0])
}

fn extended_bmr(extra: &[(&str, f64)]) -> Suspension {
    use crate::params::ExtendedParameters;
    use crate::unit::ExtendedUnit;
    let mut map = PaperParameters::bmr().to_map();
    for (k, v) in extra {
        map.insert(k.to_string(), *v);
    }
    Suspension::Unit(AnyUnit::Extended(Box::new(ExtendedUnit::new(ExtendedParameters::from_map(&map).unwrap()))))
}

#[test]
fn with_hydro_gas_units_the_road_s_work_is_the_losses_and_the_change_of_stored_energy() {
    // The BMR unit in the paper model (its oil-mass error counted), the extended model with
    // entrained air and end stops, and thermal charges (ideal and real nitrogen), on a quarter
    // vehicle over an ISO 8608 road and over a bump that lifts the wheel off.
    let thermal = |gas: &str| {
        let mut m = PaperParameters::bmr().to_map();
        m.insert("gas.time_constant".into(), 1.0);
        Suspension::Unit(AnyUnit::build(&m, "paper", gas).unwrap())
    };
    let units: Vec<(&str, Suspension)> = vec![
        ("paper", bmr()),
        ("extended", extended_bmr(&[("oil.air_fraction", 0.005), ("end_stop.compression_travel", 0.06), ("end_stop.rebound_travel", 0.06), ("end_stop.stiffness", 2e7), ("end_stop.damping", 2e8)])),
        ("paper, thermal", thermal("thermal")),
        ("paper, real gas", thermal("real")),
    ];
    let iso = Iso8608::new(crate::road::class_gd0("E").unwrap(), 0.011, 2.83, 3, 200.0).unwrap();
    let bump = Obstacle::new("bump", 0.1, Some(0.8), 2.0).unwrap();
    // Samples: the powers are integrated by the trapezoid rule, whose error at the bump's
    // kinks (the road's slope jumps there) falls as the sampling interval: 3e-4 at 20 kHz.
    let roads: [(&str, &dyn crate::road::Road, f64, f64, f64); 2] = [("ISO E", &iso, 10.0, 8.0, 5_000.0), ("bump", &bump, 12.0, 1.5, 20_000.0)];
    for (name, sus) in units {
        for (road_name, road, speed, duration, rate) in roads {
            let v = quarter(sus.clone());
            let t = times(duration, rate);
            let r = ride(&v, road, speed, &t, &RideOptions { rtol: 1e-8, atol: 1e-10, ..RideOptions::default() }).unwrap();
            let (work, lost, error, stored) = energy_balance(&r, &t, 1);
            let balance = work - lost - error - stored;
            eprintln!("{name} on {road_name}: road {work:.3} J, lost {lost:.3} J, mass error {error:.4} J, stored {stored:.4} J: off by {:.2e} of the losses", balance / lost);
            assert!(balance.abs() < 1e-3 * lost, "{name} on {road_name}: road {work} J, lost {lost} J, mass error {error} J, stored {stored} J: off by {balance} J");
            if name.starts_with("extended") {
                assert!(r.column("unit_mass_error_power_0").unwrap().iter().all(|p| *p == 0.0));
            }
        }
    }
    // Every kind of station under one hull in pitch: paper, extended and thermal units and a linear
    // element, through arms and direct.
    let v = mixed();
    let t = times(1.5, 20_000.0);
    let r = ride(&v, &bump, 12.0, &t, &RideOptions { rtol: 1e-8, atol: 1e-10, ..RideOptions::default() }).unwrap();
    let (work, lost, error, stored) = energy_balance(&r, &t, 4);
    let balance = work - lost - error - stored;
    eprintln!("mixed pitch plane on bump: road {work:.3} J, lost {lost:.3} J, mass error {error:.4} J, stored {stored:.4} J: off by {:.2e} of the losses", balance / lost);
    assert!(balance.abs() < 1e-3 * lost, "mixed: off by {balance} J of {lost} J");
}

#[test]
fn the_wheel_force_through_the_arm_does_the_unit_s_work() {
    // Virtual work: int F_w dw over a travel equals int F ds of the unit over the stroke it moves,
    // F_w = r F the static wheel force of the paper's Fig. 1 through the arm.
    let unit = PaperUnit::new(PaperParameters::bmr());
    let m = arm();
    let f = |s: f64| unit.static_force(s);
    let n = 4000;
    let (w0, w1) = (-0.08, 0.1);
    let (mut by_wheel, mut by_unit) = (0.0, 0.0);
    for k in 0..n {
        let (a, b) = (w0 + (w1 - w0) * k as f64 / n as f64, w0 + (w1 - w0) * (k + 1) as f64 / n as f64);
        let (la, lb, lm) = (m.at(a).unwrap(), m.at(b).unwrap(), m.at(0.5 * (a + b)).unwrap());
        by_wheel += lm.ratio * f(lm.s) * (b - a);
        by_unit += f(0.5 * (la.s + lb.s)) * (lb.s - la.s);
    }
    assert!((by_wheel / by_unit - 1.0).abs() < 1e-5, "{by_wheel} vs {by_unit}");
    // And a ride's columns keep F_w = r F + F_stop at every sample.
    let v = pitch_plane(3, bmr);
    let r = ride(&v, &Obstacle::new("bump", 0.08, Some(0.8), 2.0).unwrap(), 8.0, &times(1.5, 400.0), &RideOptions::default()).unwrap();
    for i in 0..3 {
        let (fw, ratio, force, stop) = (r.column(&format!("wheel_force_{i}")).unwrap(), r.column(&format!("motion_ratio_{i}")).unwrap(), r.column(&format!("unit_force_{i}")).unwrap(), r.column(&format!("stop_force_{i}")).unwrap());
        for k in 0..fw.len() {
            assert!((fw[k] - (ratio[k] * force[k] + stop[k])).abs() <= 1e-9 * fw[k].abs());
        }
    }
}

/// The built-in `bmr-quarter` (python/hydrogas/data/vehicles/bmr-quarter.toml), on the paper
/// model, without its bump and rebound stops.
fn bmr_quarter_without_stops() -> Vehicle {
    let st = Station::new("stations[0]", "1".into(), 0.0, bmr(), Mounting::Direct, 250.0, 1.0e6, 1.5e3, None, None).unwrap();
    Vehicle::new("bmr-quarter".into(), G, Hull { mass: 5125.40, pitch_inertia: 0.0, seat_x: 0.0 }, vec![st]).unwrap()
}

/// Records the compression chamber's volume `V_2 - A_2 Z + A_f X` (docs/physics.md section 3),
/// worked out here from the state, at every sample.
struct Chamber<'a> {
    sys: &'a system::VehicleSystem<'a>,
    unit: PaperUnit,
    seen: Vec<(f64, f64)>,
    halt: Option<String>,
}

impl crate::solver::Watch<Vec<f64>> for Chamber<'_> {
    fn sample(&mut self, _k: usize, t: f64, y: &Vec<f64>) {
        let z = -self.sys.linkage(0, y).s;
        let x = y[self.sys.offsets[0] + 2 + crate::unit::paper::X];
        let p = &self.unit.params;
        self.seen.push((t, p.compression_volume - p.piston_area * z + p.float_area * x));
    }
    fn step(&mut self, _t: f64, y: &Vec<f64>) {
        let o = self.sys.offsets[0] + 2;
        self.halt = AnyUnit::Paper(self.unit).driven().emptied(&y[o..o + 4], -self.sys.linkage(0, y).s);
    }
    fn halt(&mut self) -> Option<String> {
        self.halt.take()
    }
}

#[test]
fn a_chamber_that_empties_ends_the_ride_at_once_when_its_volume_reaches_zero() {
    // Without its bump stop, a 150 mm / 3 m sine at 30 km/h drives the unit through the end of
    // its compression stroke (0.269 m), where its compression chamber empties.
    let v = bmr_quarter_without_stops();
    let road = Sine::new(0.15, 3.0).unwrap();
    let speed = 30.0 / 3.6;
    let failure = |r: Result<_, Error>| match r {
        Err(Error::Solver(f)) => f,
        other => panic!("expected the chamber to empty, got {:?}", other.map(|s: crate::solver::SolverStats| s.accepted_steps)),
    };
    let f = failure(ride(&v, &road, speed, &times(120.0, 200.0), &RideOptions::default()).map(|r| r.stats));
    assert!(f.reason.starts_with("station 0: the compression chamber volume went to zero (the paper model keeps no oil mass"), "{}", f.reason);
    assert!(f.time > 0.0 && f.time < 20.0, "{}", f.time);
    // The same run on the bare integrator (the ride's settings), sampled every 10 us over its
    // last 2 %: the halt comes where the volume, extrapolated from the last samples, reaches zero.
    let sys = system::VehicleSystem::new(&v, &road, speed);
    let unit = PaperUnit::new(PaperParameters::bmr());
    let o = RideOptions::default();
    let mut atol = vec![o.atol; sys.dim];
    let tol = AnyUnit::Paper(unit).driven().tolerances(o.atol.max(o.rtol), o.rtol);
    atol[sys.offsets[0] + 2..sys.offsets[0] + 2 + tol.len()].copy_from_slice(&tol);
    let t: Vec<f64> = (0..=(0.02 * f.time / 1e-5) as usize).map(|k| 0.98 * f.time + k as f64 * 1e-5).collect();
    let mut rec = Chamber { sys: &sys, unit, seen: Vec::new(), halt: None };
    let opts = crate::solver::SolverOptions { rtol: o.rtol, method: o.method, h_max: road.shortest_feature() / (8.0 * speed), ..Default::default() };
    let g = failure(crate::solver::integrate(&sys, 0.0, sys.initial_state(), &atol, &t, &opts, &mut rec).map_err(Error::from));
    assert!(g.reason.contains("compression chamber volume went to zero"), "{}", g.reason);
    let n = rec.seen.len();
    assert!(n > 100, "{n} samples");
    let ((t0, v0), (t1, v1)) = (rec.seen[n - 2], rec.seen[n - 1]);
    let size = unit.params.compression_volume;
    assert!(v1 > 0.0 && v1 < v0 && v1 < 1e-2 * size, "{v0} {v1} of {size}");
    let crossing = t1 + v1 * (t1 - t0) / (v0 - v1);
    eprintln!("ride stopped at {} s; the bare run at {} s, its volume reaching zero at {crossing} s", f.time, g.time);
    assert!((crossing - g.time).abs() < 2e-5, "halt at {} s, the volume reaches zero at {crossing} s", g.time);
    assert!((f.time - g.time).abs() < 1e-3, "the ride stopped at {} s, the bare run at {} s", f.time, g.time);
}

#[test]
fn a_ride_through_bump_stop_contact_completes_and_its_energy_balance_closes() {
    // The built-in `bmr-quarter`'s station and stops on the extended model (which keeps its oil
    // mass, so no chamber drains), on a 100 mm / 7 m sine (1.2 Hz at 30 km/h, near the hull's
    // bounce) that drives it into the bump stop at every wave.
    let stop = Some(Stop { travel: 0.15, stiffness: 5e6, damping: 2e6 });
    let st = Station::new("stations[0]", "1".into(), 0.0, extended_bmr(&[]), Mounting::Direct, 250.0, 1.0e6, 1.5e3, stop, stop).unwrap();
    let v = Vehicle::new("bmr-quarter".into(), G, Hull { mass: 5125.40, pitch_inertia: 0.0, seat_x: 0.0 }, vec![st]).unwrap();
    let road = Sine::new(0.1, 7.0).unwrap();
    let t = times(6.0, 20_000.0);
    let r = ride(&v, &road, 30.0 / 3.6, &t, &RideOptions { rtol: 1e-8, atol: 1e-10, ..RideOptions::default() }).unwrap();
    let stops = r.column("stop_force_0").unwrap().iter().filter(|f| **f != 0.0).count();
    assert!(stops > 100, "the run must touch a stop ({stops} samples)");
    let (work, lost, error, stored) = energy_balance(&r, &t, 1);
    let balance = work - lost - error - stored;
    eprintln!("bump-stop contact: {stops} samples, road {work:.3} J, lost {lost:.3} J, stored {stored:.4} J: off by {:.2e} of the losses", balance / lost);
    assert!(balance.abs() < 1e-3 * lost, "road {work} J, lost {lost} J, stored {stored} J: off by {balance} J");
    // And at the ride's default tolerances it completes too.
    ride(&v, &road, 30.0 / 3.6, &times(20.0, 200.0), &RideOptions::default()).unwrap();
}

#[test]
fn the_implicit_integrator_rides_as_the_rosenbrock_one_does() {
    // The closed form: the linear quarter vehicle's steady response on a sine road, ridden with
    // ESDIRK4 (solver::integrate_esdirk) in RODAS4's place.
    let implicit = Some((&crate::solver::ESDIRK4, crate::solver::Newton::default()));
    let v = linear_quarter();
    let (ms, mu) = (v.hull.mass, v.statics.stations[0].unsprung_mass);
    let (speed, amplitude, wavelength) = (10.0, 0.005, 2.5);
    let omega = 2.0 * std::f64::consts::PI * speed / wavelength;
    let t = times(12.0, 400.0);
    let r = ride(&v, &Sine::new(amplitude, wavelength).unwrap(), speed, &t, &RideOptions { rtol: 1e-7, atol: 1e-9, implicit, ..RideOptions::default() }).unwrap();
    let (hb, _) = quarter_response(ms, mu, LIN_K, LIN_C, 1.2e6, 800.0, omega);
    let acc = omega * omega * hb.abs2().sqrt() * amplitude;
    let got = steady_amplitude(r.column("hull_heave_acc").unwrap(), &t, omega, 8.0);
    assert!((got / acc - 1.0).abs() < 5e-3, "acceleration {got} vs {acc}");
    assert!(r.stats.newton_iterations > 0);
    // A second implementation: the BMR unit's quarter vehicle on an ISO road, against RODAS4 at rtol 1e-8.
    let v = quarter(bmr());
    let road = Iso8608::new(crate::road::class_gd0("D").unwrap(), 0.011, 2.83, 1, 60.0).unwrap();
    let t = times(5.0, 200.0);
    let reference = ride(&v, &road, 30.0 / 3.6, &t, &RideOptions { rtol: 1e-8, atol: 1e-10, ..RideOptions::default() }).unwrap();
    let r = ride(&v, &road, 30.0 / 3.6, &t, &RideOptions { rtol: 1e-7, atol: 1e-9, implicit, ..RideOptions::default() }).unwrap();
    let (a, b) = (r.column("hull_heave_acc").unwrap(), reference.column("hull_heave_acc").unwrap());
    let rms = (b.iter().map(|x| x * x).sum::<f64>() / b.len() as f64).sqrt();
    let worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    eprintln!("ESDIRK4 at rtol 1e-7 against RODAS4 at 1e-8: largest hull-acceleration difference {:.2e} of its r.m.s., {:?}", worst / rms, r.stats);
    assert!(worst < 2e-3 * rms, "{worst} of {rms}");
}

/// A state of `sys` off equilibrium, every state moved by its own amount (wheels in bump and
/// rebound, units off their static state).
fn shaken(sys: &system::VehicleSystem) -> Vec<f64> {
    let mut y = sys.initial_state();
    for (k, v) in y.iter_mut().enumerate().take(sys.nh) {
        *v = [0.01, 0.004, -0.2, 0.05][k];
    }
    for (i, st) in sys.vehicle.stations.iter().enumerate() {
        let o = sys.offsets[i];
        y[o] = 0.03 * ((i as f64) * 1.7).sin();
        y[o + 1] = 0.5 * ((i as f64) * 0.9 + 0.3).cos();
        if let Suspension::Unit(u) = &st.suspension {
            for (k, tol) in u.driven().tolerances(1e-3, 0.0).iter().enumerate() {
                y[o + 2 + k] += tol * (1.0 + 0.3 * k as f64 + 0.1 * i as f64);
            }
        }
    }
    y
}

#[test]
fn the_fixed_size_jacobian_and_stage_solve_are_the_run_time_sized_ones() {
    use crate::solver::Rosenbrock;
    let linear = || Suspension::Linear { stiffness: 2e5, damping: 3e3, static_force: -4e4 };
    // A thermal charge: 5 unit states, a block of 7.
    let thermal = || {
        let mut map = PaperParameters::bmr().to_map();
        map.insert("gas.time_constant".into(), 2.0);
        Suspension::Unit(AnyUnit::build(&map, "paper", "thermal").unwrap())
    };
    let vehicles = [quarter(bmr()), quarter(thermal()), linear_quarter(), pitch_plane(6, bmr), pitch_plane(4, thermal), pitch_plane(3, linear), pitch_plane(2, || extended_bmr(&[("oil.air_fraction", 0.01)]))];
    let road = Iso8608::new(1024e-6, 0.011, 2.83, 5, 200.0).unwrap();
    for v in &vehicles {
        let sys = system::VehicleSystem::new(v, &road, 10.0);
        let y = shaken(&sys);
        let mut jac = sys.new_jacobian();
        sys.jacobian(1.37, &y, &mut jac);
        // The fixed-size blocks are the run-time sized ones, to the bit.
        let mut general = sys.new_jacobian();
        sys.jacobian_general(1.37, &y, &mut general);
        assert_eq!((&jac.hh, &jac.ss, &jac.sh, &jac.hs), (&general.hh, &general.ss, &general.sh, &general.hs), "{}", v.name);
        let n = sys.dim;
        for diag in [437.0, 3.1e4] {
            let (mut fixed, mut mixed) = (sys.new_factor(), sys.new_factor_mixed());
            assert!(sys.factor(&jac, diag, &mut fixed) && sys.factor(&jac, diag, &mut mixed), "{}", v.name);
            for seed in 0..3 {
                let b: Vec<f64> = (0..n).map(|k| ((k + 7 * seed) as f64 * 0.77).sin() * 10f64.powi(k as i32 % 5 - 2)).collect();
                let (mut x, mut z) = (b.clone(), b.clone());
                sys.solve_factored(&fixed, &mut x);
                sys.solve_factored(&mixed, &mut z);
                for k in 0..n {
                    assert!((x[k] - z[k]).abs() <= 1e-12 * z[k].abs().max(1e-300), "{} [{k}]: {} vs {}", v.name, x[k], z[k]);
                }
                // And it solves the stage matrix `diag I - J` (the dense Jacobian).
                let j = dense(&sys, &jac);
                for r in 0..n {
                    let res: f64 = (0..n).map(|c| (if r == c { diag } else { 0.0 } - j[r][c]) * x[c]).sum::<f64>() - b[r];
                    let size: f64 = (0..n).map(|c| ((if r == c { diag } else { 0.0 } - j[r][c]) * x[c]).abs()).sum();
                    assert!(res.abs() <= 1e-10 * size.max(b[r].abs()).max(1e-300), "{} row {r}: residual {res}", v.name);
                }
            }
        }
    }
}

#[test]
fn a_ride_keeping_some_columns_records_them_as_the_whole_ride_does() {
    // Travels and forces alone (no unit column, no energy: the units' own numbers are skipped),
    // then with a unit's pressure, then the energy: each the full ride's columns to the bit.
    let v = pitch_plane(2, bmr);
    let road = Iso8608::new(1024e-6, 0.011, 2.83, 5, 60.0).unwrap();
    let t = times(2.0, 100.0);
    let all = ride(&v, &road, 8.0, &t, &RideOptions::default()).unwrap();
    for keep in [vec!["hull_heave_acc", "wheel_travel_0", "unit_force_1", "tyre_force_0"], vec!["p2_1", "seat_acc"], vec!["energy_stored"]] {
        let keep: Vec<String> = keep.into_iter().map(String::from).collect();
        let some = ride_keeping(&v, &road, 8.0, &t, &RideOptions::default(), Some(&keep)).unwrap();
        assert_eq!(some.columns.len(), keep.len() + 1);
        for (name, col) in &some.columns {
            assert_eq!(col.as_slice(), all.column(name).unwrap(), "{name}");
        }
        assert_eq!(some.stats, all.stats);
    }
}
