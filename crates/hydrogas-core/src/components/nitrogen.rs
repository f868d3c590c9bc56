//! Real-gas nitrogen: the reference equation of state of Span, Lemmon,
//! Jacobsen, Wagner and Yokozeki (J. Phys. Chem. Ref. Data 29(6), 1361-1433,
//! 2000), a Helmholtz energy `a(rho, T) / (R T) = alpha0(delta, tau) + alphar(delta, tau)`
//! in `delta = rho / rho_c`, `tau = T_c / T`. Every property is a derivative of it:
//!
//! - `P = rho R T (1 + delta alphar_delta)`
//! - `u = R T tau (alpha0_tau + alphar_tau)`
//! - `c_v = -R tau^2 (alpha0_tautau + alphar_tautau)`
//! - `(dP/dT)_rho = rho R (1 + delta alphar_delta - delta tau alphar_deltatau)`
//!
//! The energy equation of a closed charge (`components::thermal_gas`) needs
//! `P` and the heating number `b = T (dP/dT)_rho / (rho c_v T)` (`gamma - 1`
//! for an ideal gas): `dT/dt = -T b (dV/dt) / V`. This is the exact equation,
//! a few microseconds an evaluation; `components::nitrogen_table` holds the
//! fast interpolant the units run on.

/// Specific gas constant (J/(kg K)): `8.31451 J/(mol K) / 0.02801348 kg/mol`.
pub const R: f64 = 8.31451 / 0.02801348;
/// Critical temperature (K), the reducing temperature.
pub const T_C: f64 = 126.192;
/// Critical density (kg/m^3), the reducing density: `11.1839 mol/dm^3`.
pub const RHO_C: f64 = 11183.900 * 0.02801348;

/// The temperatures (K) this project takes the equation over: well above the
/// critical point (no condensation anywhere in it) and inside the range the
/// equation was fitted to (63-2000 K).
pub const TEMPERATURE_RANGE: (f64, f64) = (200.0, 700.0);
/// The pressures (Pa) this project takes the equation over (the equation
/// itself holds to 2.2 GPa).
pub const PRESSURE_RANGE: (f64, f64) = (1e3, 200e6);

/// Ideal part: `ln delta + a1 + a2 tau + c ln tau + sum n_k tau^-k + m ln(1 - exp(-v tau / T_c))`
/// (the equation's ideal-gas heat capacity, in Helmholtz form).
const IDEAL_LEAD: (f64, f64) = (-12.76952708, -0.00784163);
const IDEAL_LOG_TAU: f64 = 2.5;
const IDEAL_POWER: [(f64, f64); 3] = [(-1.934819e-4, -1.0), (-1.247742e-5, -2.0), (6.678326e-8, -3.0)];
const IDEAL_EINSTEIN: (f64, f64) = (1.012941, 3364.011);

/// Residual terms `n delta^d tau^t exp(-delta^l)` (`l = 0`: no exponential), Table 17 of the paper.
const POWER_TERMS: [(f64, i32, f64, i32); 32] = [
    (0.924803575275, 1, 0.25, 0),
    (-0.492448489428, 1, 0.875, 0),
    (0.661883336938, 2, 0.5, 0),
    (-1.92902649201, 2, 0.875, 0),
    (-0.0622469309629, 3, 0.375, 0),
    (0.349943957581, 3, 0.75, 0),
    (0.564857472498, 1, 0.5, 1),
    (-1.61720005987, 1, 0.75, 1),
    (-0.481395031883, 1, 2.0, 1),
    (0.421150636384, 3, 1.25, 1),
    (-0.0161962230825, 3, 3.5, 1),
    (0.172100994165, 4, 1.0, 1),
    (0.00735448924933, 6, 0.5, 1),
    (0.0168077305479, 6, 3.0, 1),
    (-0.00107626664179, 7, 0.0, 1),
    (-0.0137318088513, 7, 2.75, 1),
    (0.000635466899859, 8, 0.75, 1),
    (0.00304432279419, 8, 2.5, 1),
    (-0.0435762336045, 1, 4.0, 2),
    (-0.0723174889316, 2, 6.0, 2),
    (0.0389644315272, 3, 6.0, 2),
    (-0.021220136391, 4, 3.0, 2),
    (0.00408822981509, 5, 3.0, 2),
    (-5.51990017984e-05, 8, 6.0, 2),
    (-0.0462016716479, 4, 16.0, 3),
    (-0.00300311716011, 5, 11.0, 3),
    (0.0368825891208, 5, 15.0, 3),
    (-0.0025585684622, 8, 12.0, 3),
    (0.00896915264558, 3, 12.0, 4),
    (-0.0044151337035, 5, 7.0, 4),
    (0.00133722924858, 6, 4.0, 4),
    (0.000264832491957, 9, 16.0, 4),
];

/// Gaussian terms `n delta^d tau^t exp(-eta (delta - 1)^2 - beta (tau - gamma)^2)`: `(n, d, t, eta, beta, gamma)`.
const GAUSSIAN_TERMS: [(f64, i32, f64, f64, f64, f64); 4] = [
    (19.6688194015, 1, 0.0, 20.0, 325.0, 1.16),
    (-20.911560073, 1, 1.0, 20.0, 325.0, 1.16),
    (0.0167788306989, 3, 2.0, 15.0, 300.0, 1.13),
    (2627.67566274, 2, 3.0, 25.0, 275.0, 1.25),
];

/// The reduced derivatives of a Helmholtz part, each times its powers of
/// `delta` and `tau` (`d = delta alpha_delta`, `dd = delta^2 alpha_deltadelta`, ...).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Derivatives {
    pub d: f64,
    pub dd: f64,
    pub t: f64,
    pub tt: f64,
    pub dt: f64,
}

/// `alphar` and its derivatives. A term `T = n delta^d tau^t exp(psi)` has
/// `delta T_delta = T A`, `delta^2 T_deltadelta = T (A^2 - d + delta^2 psi_deltadelta)`,
/// `tau T_tau = T B`, `tau^2 T_tautau = T (B^2 - t + tau^2 psi_tautau)`,
/// `delta tau T_deltatau = T A B`, with `A = d + delta psi_delta`, `B = t + tau psi_tau`.
pub fn residual(delta: f64, tau: f64) -> Derivatives {
    let mut r = Derivatives::default();
    let mut add = |value: f64, d: f64, t: f64, a: f64, b: f64, psi_dd: f64, psi_tt: f64| {
        r.d += value * a;
        r.dd += value * (a * a - d + psi_dd);
        r.t += value * b;
        r.tt += value * (b * b - t + psi_tt);
        r.dt += value * a * b;
    };
    for &(n, d, t, l) in &POWER_TERMS {
        let (d, l) = (d as f64, l as f64);
        let dl = if l == 0.0 { 0.0 } else { delta.powf(l) };
        let value = n * delta.powf(d) * tau.powf(t) * (-dl).exp();
        add(value, d, t, d - l * dl, t, -l * (l - 1.0) * dl, 0.0);
    }
    for &(n, d, t, eta, beta, gamma) in &GAUSSIAN_TERMS {
        let d = d as f64;
        let value = n * delta.powf(d) * tau.powf(t) * (-eta * (delta - 1.0).powi(2) - beta * (tau - gamma).powi(2)).exp();
        let a = d - 2.0 * eta * delta * (delta - 1.0);
        let b = t - 2.0 * beta * tau * (tau - gamma);
        add(value, d, t, a, b, -2.0 * eta * delta * delta, -2.0 * beta * tau * tau);
    }
    r
}

/// The ideal part's `tau` derivatives (`t = tau alpha0_tau`, `tt = tau^2 alpha0_tautau`).
pub fn ideal(tau: f64) -> Derivatives {
    let mut t = IDEAL_LEAD.1 * tau + IDEAL_LOG_TAU;
    let mut tt = -IDEAL_LOG_TAU;
    for (n, k) in IDEAL_POWER {
        let v = n * tau.powf(k);
        t += k * v;
        tt += k * (k - 1.0) * v;
    }
    let (m, theta) = IDEAL_EINSTEIN;
    let x = theta * tau / T_C;
    let e = (-x).exp();
    t += m * x * e / (1.0 - e);
    tt -= m * x * x * e / ((1.0 - e) * (1.0 - e));
    Derivatives { d: 1.0, dd: -1.0, t, tt, dt: 0.0 }
}

fn reduced(rho: f64, temperature: f64) -> (f64, f64) {
    (rho / RHO_C, T_C / temperature)
}

/// `P = rho R T (1 + a)` (Pa) from the compressibility excess `a = Z - 1`.
pub fn pressure_from_excess(rho: f64, temperature: f64, a: f64) -> f64 {
    rho * R * temperature * (1.0 + a)
}

/// Pressure (Pa) at density `rho` (kg/m^3) and temperature (K).
pub fn pressure(rho: f64, temperature: f64) -> f64 {
    let (delta, tau) = reduced(rho, temperature);
    pressure_from_excess(rho, temperature, residual(delta, tau).d)
}

/// `(dP/drho)_T` (Pa m^3/kg).
pub fn pressure_by_density(rho: f64, temperature: f64) -> f64 {
    let (delta, tau) = reduced(rho, temperature);
    let r = residual(delta, tau);
    R * temperature * (1.0 + 2.0 * r.d + r.dd)
}

/// Specific internal energy (J/kg), from the equation's reference state.
pub fn internal_energy(rho: f64, temperature: f64) -> f64 {
    let (delta, tau) = reduced(rho, temperature);
    R * temperature * (ideal(tau).t + residual(delta, tau).t)
}

/// Isochoric heat capacity (J/(kg K)).
pub fn isochoric_heat_capacity(rho: f64, temperature: f64) -> f64 {
    let (delta, tau) = reduced(rho, temperature);
    -R * (ideal(tau).tt + residual(delta, tau).tt)
}

/// The compressibility excess `a = Z - 1 = P / (rho R T) - 1`, the heating
/// number `b = (dP/dT)_rho / (rho c_v)` and `c_v / R`: the numbers the energy
/// equation runs on, from one evaluation of the Helmholtz energy.
pub fn numbers(rho: f64, temperature: f64) -> [f64; 3] {
    let (delta, tau) = reduced(rho, temperature);
    let r = residual(delta, tau);
    let cv = -(ideal(tau).tt + r.tt);
    [r.d, (1.0 + r.d - r.dt) / cv, cv]
}

/// `(a, b)` of [`numbers`].
pub fn excess_and_heating(rho: f64, temperature: f64) -> (f64, f64) {
    let [a, b, _] = numbers(rho, temperature);
    (a, b)
}

/// The density (kg/m^3) at pressure `p` (Pa) and temperature (K), by Newton's
/// method from the ideal gas; `None` where it does not converge.
pub fn density(p: f64, temperature: f64) -> Option<f64> {
    let mut rho = p / (R * temperature);
    for _ in 0..100 {
        let step = (pressure(rho, temperature) - p) / pressure_by_density(rho, temperature);
        // Halve steps that would leave the physical side (a negative density).
        rho = if step < rho { rho - step } else { 0.5 * rho };
        if step.abs() <= 1e-14 * rho {
            return Some(rho);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_derivatives_are_those_of_the_helmholtz_energy() {
        // alphar itself, to difference: sum of the terms.
        let alphar = |delta: f64, tau: f64| {
            let p: f64 = POWER_TERMS.iter().map(|&(n, d, t, l)| n * delta.powi(d) * tau.powf(t) * if l == 0 { 1.0 } else { (-delta.powi(l)).exp() }).sum();
            let g: f64 = GAUSSIAN_TERMS
                .iter()
                .map(|&(n, d, t, eta, beta, gamma)| n * delta.powi(d) * tau.powf(t) * (-eta * (delta - 1.0).powi(2) - beta * (tau - gamma).powi(2)).exp())
                .sum();
            p + g
        };
        for (delta, tau) in [(0.3, 0.5), (1.2, 0.9), (2.1, 0.3)] {
            let r = residual(delta, tau);
            let h = 1e-5;
            let fd = |f: &dyn Fn(f64, f64) -> f64, dd: f64, dt: f64| (f(delta + dd, tau + dt) - f(delta - dd, tau - dt)) / (2.0 * h);
            let by_d = fd(&alphar, h, 0.0);
            let by_t = fd(&alphar, 0.0, h);
            let by_dd = (alphar(delta + h, tau) - 2.0 * alphar(delta, tau) + alphar(delta - h, tau)) / (h * h);
            let by_tt = (alphar(delta, tau + h) - 2.0 * alphar(delta, tau) + alphar(delta, tau - h)) / (h * h);
            let by_dt = (alphar(delta + h, tau + h) - alphar(delta + h, tau - h) - alphar(delta - h, tau + h) + alphar(delta - h, tau - h)) / (4.0 * h * h);
            let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * (1.0 + b.abs());
            assert!(close(r.d, delta * by_d, 1e-8), "{} {}", r.d, delta * by_d);
            assert!(close(r.t, tau * by_t, 1e-8));
            assert!(close(r.dd, delta * delta * by_dd, 1e-5));
            assert!(close(r.tt, tau * tau * by_tt, 1e-5));
            assert!(close(r.dt, delta * tau * by_dt, 1e-5));
        }
    }

    #[test]
    fn density_inverts_pressure() {
        for (p, t) in [(1e6, 300.0), (40e6, 250.0), (60e6, 450.0), (150e6, 160.0)] {
            let rho = density(p, t).unwrap();
            assert!((pressure(rho, t) / p - 1.0).abs() < 1e-12);
        }
    }
}
