use super::*;
use crate::params::PaperParameters;
use crate::road::{Iso8608, Obstacle, Sine};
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
    let hull = Hull { mass: 40_000.0, pitch_inertia: 0.0, seat_x: 0.0 };
    let err = Vehicle::new("heavy".into(), G, hull, vec![station(0, 0.0, bmr(), Mounting::Direct)]).unwrap_err().to_string();
    assert!(err.contains("stations[0].suspension") && err.contains("stroke"), "{err}");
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
