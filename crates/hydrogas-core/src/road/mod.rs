//! What a vehicle drives over: the road's elevation `h(d)` against the
//! distance `d` along it (docs/vehicle.md, roads; z up, `h` up). A road is
//! flat (`h = 0`) before `d = 0`, where the vehicle stands at its static
//! equilibrium, so a run starts from rest on level ground. Every road is at
//! least continuous with a bounded slope, and smooth (C2) wherever its
//! definition allows, since the tyre's damper sees the slope as a velocity.
//!
//! - [`Sine`]: amplitude and wavelength (the paper's `f = v / a`).
//! - [`Iso8608`]: a random road of a class A-H (or a `G_d(n_0)`), from a seed.
//! - [`Obstacle`]: half-sine bump or pothole, smoothed step, ramp.
//! - [`Measured`]: a measured profile (distance, elevation) as a natural cubic spline.

mod iso8608;
mod measured;
mod obstacle;
mod sine;

pub use iso8608::{class_gd0, Iso8608, ISO8608_CLASSES};
pub use measured::Measured;
pub use obstacle::Obstacle;
pub use sine::Sine;

/// Elevation (m), slope `dh/dd` and curvature `d2h/dd2` (1/m) at one distance.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Profile {
    pub h: f64,
    pub slope: f64,
    pub curvature: f64,
}

impl Profile {
    pub const FLAT: Profile = Profile { h: 0.0, slope: 0.0, curvature: 0.0 };
}

/// A road profile. Cheap to evaluate: a vehicle asks it for every wheel at every stage.
pub trait Road: Sync + Send {
    /// The profile at distance `d` (m); flat before `d = 0`.
    fn at(&self, d: f64) -> Profile;
    /// How a message names this road.
    fn describe(&self) -> String;
    /// The shortest length (m) over which the road changes: a run's steps
    /// are held to a fraction of the time a wheel takes to cross it, so
    /// that no step can leap over an obstacle on level road.
    fn shortest_feature(&self) -> f64;
}

/// The road as a tyre of contact length `length` (m) sees it at `d`: the moving average of the
/// elevation over the contact patch, `h_L(d) = (1/L) int_{d-L/2}^{d+L/2} h`, with its slope
/// `(h(d + L/2) - h(d - L/2)) / L` and curvature `(h'(d + L/2) - h'(d - L/2)) / L`, exact
/// derivatives of the average (docs/vehicle.md section 3.1). A wave of wavelength `a` passes
/// attenuated by `sin(pi L / a) / (pi L / a)`, the filter's closed form, and waves of
/// `a = L / k` not at all. The integral by 5-point Gauss-Legendre over panels of at most
/// 1/16 of the road's shortest feature (exact for polynomials of degree 9 on each panel).
/// Inlined: a vehicle asks it of every wheel at every stage, most often of a tyre without a length.
#[inline]
pub fn averaged(road: &dyn Road, d: f64, length: f64) -> Profile {
    if !(length > 0.0) {
        return road.at(d);
    }
    contact_average(road, d, length)
}

/// [`averaged`] over a contact length `length > 0`.
fn contact_average(road: &dyn Road, d: f64, length: f64) -> Profile {
    const NODES: [(f64, f64); 5] = [
        (0.0, 0.568_888_888_888_888_9),
        (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
        (0.906_179_845_938_664, 0.236_926_885_056_189_1),
    ];
    let (a, b) = (d - 0.5 * length, d + 0.5 * length);
    let panels = ((16.0 * length / road.shortest_feature()).ceil() as usize).clamp(1, 256);
    let w = length / panels as f64;
    let mut sum = 0.0;
    for k in 0..panels {
        let mid = a + (k as f64 + 0.5) * w;
        for (x, wt) in NODES {
            sum += wt * road.at(mid + 0.5 * w * x).h;
        }
    }
    let (lo, hi) = (road.at(a), road.at(b));
    Profile { h: 0.5 * w * sum / length, slope: (hi.h - lo.h) / length, curvature: (hi.slope - lo.slope) / length }
}

/// Checks that `value` of `key` is finite and positive.
pub(crate) fn positive(key: &str, value: f64) -> Result<f64, crate::Error> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(crate::Error::parameter(key, format!("must be positive and finite, got {value}")))
    }
}

/// Checks that `value` of `key` is finite.
pub(crate) fn finite(key: &str, value: f64) -> Result<f64, crate::Error> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(crate::Error::parameter(key, format!("must be a finite number, got {value}")))
    }
}
