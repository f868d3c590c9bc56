//! Static equilibrium of a vehicle under gravity, by Newton's method.
//!
//! Unknowns: hull heave `z_b` and pitch `theta` (heave alone for a quarter
//! vehicle) from the reference position, and each wheel's height `zeta_i`
//! (0 with its tyre just touching level road). Wheel travel from the
//! reference `omega_i = zeta_i - z_b - x_i theta` sets the element's
//! `s_i(omega_i)` and motion ratio `r_i` (`geometry`); its static tension
//! `F_i(s_i)` (a unit's from `unit::statics`, the one static solver) gives
//! the wheel force `F_w,i = r_i F_i`. Residuals:
//!
//! - wheel: `k_t,i (-zeta_i) - m_u,i g - F_w,i = 0` (tyre, weight, suspension);
//! - hull: `sum F_w,i - M g = 0` and, in pitch, `sum x_i F_w,i = 0`.
//!
//! The Jacobian is exact (`dF_w/domega = r' F + r^2 dF/ds`). A Newton step
//! that would take an element past its stroke is halved; an element that
//! cannot carry its load within its stroke is an error naming its station.

use super::{Hull, Station, StationStatic, Statics, Suspension};
use crate::error::Error;
use crate::solver::DenseLu;

const ITERATIONS: usize = 100;

/// Wheel force (N) and `dF_w/domega` of a station at travel `omega` from the reference.
fn wheel_force(st: &Station, key: &str, omega: f64) -> Result<(f64, f64, f64, f64, f64), Error> {
    let link = st.mounting.at(omega).ok_or_else(|| Error::parameter(&format!("{key}.mounting"), format!("the arm cannot reach a wheel travel of {omega:.4} m")))?;
    if let Suspension::Unit(u) = &st.suspension {
        let (lo, hi) = u.driven().model().stroke();
        if !(link.s > lo && link.s < hi) {
            return Err(Error::parameter(&format!("{key}.suspension"), format!("s = {:.4} m lies outside the unit's stroke ({lo:.4} to {hi:.4} m)", link.s)));
        }
    }
    let (f, slope) = st.suspension.static_curve(link.s).map_err(|e| Error::parameter(&format!("{key}.suspension"), e.to_string()))?;
    let fw = link.ratio * f;
    let k = link.ratio_slope * f + link.ratio * link.ratio * slope;
    Ok((fw, k, link.s, f, link.ratio))
}

pub(super) fn settle(g: f64, hull: &Hull, stations: &[Station]) -> Result<Statics, Error> {
    let pitch = hull.pitch_inertia > 0.0;
    let nh = if pitch { 2 } else { 1 };
    let n = stations.len();
    let dim = nh + n;
    let unsprung: Vec<f64> = stations
        .iter()
        .map(|s| {
            let r0 = s.mounting.at(0.0).map_or(1.0, |l| l.ratio);
            s.wheel_mass + s.suspension.moving_mass() * r0 * r0
        })
        .collect();
    let total = hull.mass + unsprung.iter().sum::<f64>();
    let scale = total * g;
    let key = |i: usize| format!("stations[{i}]");
    // Start with each tyre carrying an equal share (the pitch balance follows in the iterations).
    let mut v = vec![0.0; dim];
    for (i, st) in stations.iter().enumerate() {
        v[nh + i] = -(hull.mass / n as f64 + unsprung[i]) * g / st.tyre_stiffness;
    }
    let residual = |v: &[f64]| -> Result<(Vec<f64>, Vec<f64>), Error> {
        let mut r = vec![0.0; dim];
        let mut jac = vec![0.0; dim * dim];
        r[0] = -hull.mass * g;
        for (i, st) in stations.iter().enumerate() {
            let x = if pitch { st.x } else { 0.0 };
            let omega = v[nh + i] - v[0] - if pitch { x * v[1] } else { 0.0 };
            let (fw, k, ..) = wheel_force(st, &key(i), omega)?;
            let row = nh + i;
            r[row] = -st.tyre_stiffness * v[nh + i] - unsprung[i] * g - fw;
            // d omega / d(z_b, theta, zeta_i) = (-1, -x, 1)
            jac[row * dim + row] = -st.tyre_stiffness - k;
            jac[row * dim] = k;
            r[0] += fw;
            jac[row] += k;
            jac[0] -= k;
            if pitch {
                jac[row * dim + 1] = k * x;
                r[1] += x * fw;
                jac[dim + row] += x * k;
                jac[1] -= x * k;
                jac[dim] -= x * k;
                jac[dim + 1] -= x * x * k;
            }
        }
        Ok((r, jac))
    };
    let norm = |r: &[f64]| r.iter().fold(0.0f64, |m, v| m.max(v.abs())) / scale;
    let (mut r, mut jac) = residual(&v)?;
    let mut iterations = 0;
    while norm(&r) > 1e-13 {
        iterations += 1;
        if iterations > ITERATIONS {
            // Rounding can hold the residual a little above the goal: accept what is far inside 1e-9.
            if norm(&r) < 1e-11 {
                break;
            }
            return Err(Error::parameter("stations", format!("no static equilibrium found (residual {:.3e} of the weight after {ITERATIONS} Newton steps)", norm(&r))));
        }
        let lu = DenseLu::factor(jac.clone(), dim).ok_or_else(|| Error::parameter("stations", "the static stiffness matrix is singular"))?;
        let mut step = r.clone();
        lu.solve(&mut step);
        let mut lambda = 1.0;
        let before = norm(&r);
        loop {
            let trial: Vec<f64> = v.iter().zip(&step).map(|(a, d)| a - lambda * d).collect();
            match residual(&trial) {
                Ok((rt, jt)) if norm(&rt) < before || lambda < 1e-3 => {
                    v = trial;
                    (r, jac) = (rt, jt);
                    break;
                }
                Err(e) if lambda < 1e-3 => {
                    // Where the load cannot be carried the iteration keeps running into the stroke's end.
                    return Err(match e {
                        Error::Parameter { key, reason } => Error::parameter(&key, format!("cannot carry its static load within its stroke: {reason}")),
                        other => other,
                    });
                }
                _ => lambda *= 0.5,
            }
        }
    }
    let mut out = Vec::with_capacity(n);
    for (i, st) in stations.iter().enumerate() {
        let omega = v[nh + i] - v[0] - if pitch { st.x * v[1] } else { 0.0 };
        let (fw, _, s, f, ratio) = wheel_force(st, &key(i), omega)?;
        let deflection = -v[nh + i];
        let unit_state = match &st.suspension {
            Suspension::Unit(u) => u.driven().static_state(s).map_err(|e| Error::parameter(&format!("{}.suspension", key(i)), e.to_string()))?,
            Suspension::Linear { .. } => Vec::new(),
        };
        out.push(StationStatic {
            travel: omega,
            s,
            force: f,
            motion_ratio: ratio,
            wheel_force: fw,
            tyre_force: st.tyre_stiffness * deflection,
            tyre_deflection: deflection,
            unsprung_mass: unsprung[i],
            unit_state,
        });
        if !(deflection > 0.0) {
            return Err(Error::parameter(&format!("{}.tyre_stiffness", key(i)), "the tyre carries no load at static equilibrium"));
        }
        if !(f * ratio > 0.0) {
            return Err(Error::parameter(&format!("{}.suspension", key(i)), format!("the element pulls the wheel up at static equilibrium (tension {f:.1} N)")));
        }
    }
    Ok(Statics { heave: v[0], pitch: if pitch { v[1] } else { 0.0 }, stations: out, iterations })
}
