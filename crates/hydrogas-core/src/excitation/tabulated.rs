//! A measured displacement history (a rig file's), as a natural cubic spline:
//! displacement, velocity and acceleration all continuous (C2), each the
//! derivative of the one before, so the model is driven by exactly what the
//! rig did rather than by an idealised sine.

use super::{Excitation, Kinematics};
use crate::error::Error;
use std::sync::OnceLock;

/// `s(t)` through the samples `(t_i, s_i)`: cubic between samples, with the
/// second derivatives `m_i` of the natural spline (`m_0 = m_n = 0`).
#[derive(Clone, Debug)]
pub struct Tabulated {
    /// `(t_i, s_i, m_i)` side by side: a piece reads two neighbours, one or two cache lines
    /// rather than six lines of three arrays (a road's spline has 65,000 knots).
    knots: Vec<Knot>,
    /// The travel's extremes and the rate scale, worked out on first ask: a road (a spline of
    /// 65,000 knots for a 1 km ride) asks only [`Excitation::kinematics`], and working them out
    /// took two thirds of building it.
    scales: OnceLock<((f64, f64), f64)>,
    /// `1 / h` when the samples are equally spaced (to 1e-9 of a spacing): a
    /// piece is then found by a division, not a search.
    uniform: Option<f64>,
}

/// One sample of the spline: its time, value and second derivative.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Knot {
    t: f64,
    s: f64,
    m: f64,
}

/// Two tables are equal when their knots are: the scales follow from them.
impl PartialEq for Tabulated {
    fn eq(&self, other: &Self) -> bool {
        (&self.knots, self.uniform) == (&other.knots, other.uniform)
    }
}

impl Tabulated {
    /// The spline through `(time, displacement)`: at least four samples,
    /// finite, time strictly increasing.
    pub fn new(time: Vec<f64>, displacement: Vec<f64>) -> Result<Self, Error> {
        Self::new_with_scratch(time, displacement, Vec::new())
    }

    /// [`Self::new`] with `scratch` (any contents, any length) as the elimination's working
    /// storage: a road hands its transform's spent imaginary part, one large array fewer to
    /// allocate and fault in.
    pub fn new_with_scratch(time: Vec<f64>, displacement: Vec<f64>, scratch: Vec<f64>) -> Result<Self, Error> {
        let n = time.len();
        if n != displacement.len() {
            return Err(Error::excitation(format!("{n} times but {} displacements", displacement.len())));
        }
        if n < 4 {
            return Err(Error::excitation(format!("a tabulated motion needs at least 4 samples, got {n}")));
        }
        if let Some(i) = (0..n).find(|&i| !time[i].is_finite() || !displacement[i].is_finite()) {
            return Err(Error::excitation(format!("sample {i} is not a finite number (t = {}, s = {})", time[i], displacement[i])));
        }
        if let Some(i) = (1..n).find(|&i| time[i] <= time[i - 1]) {
            return Err(Error::excitation(format!("time must increase: sample {i} at {} s follows {} s", time[i], time[i - 1])));
        }
        let m = natural_second_derivatives(&time, &displacement, scratch);
        let h = (time[n - 1] - time[0]) / (n - 1) as f64;
        let uniform = (0..n).all(|i| (time[i] - (time[0] + i as f64 * h)).abs() <= 1e-9 * h).then_some(1.0 / h);
        let knots = time.iter().zip(&displacement).zip(&m).map(|((&t, &s), &m)| Knot { t, s, m }).collect();
        Ok(Tabulated { knots, scales: OnceLock::new(), uniform })
    }

    /// The travel's extremes ([`Self::extremes`]) and the rate scale: twice the largest speed
    /// at a sample over the travel's span (at least 2 mm), at least one cycle over the record.
    fn scales(&self) -> ((f64, f64), f64) {
        *self.scales.get_or_init(|| {
            let k = &self.knots;
            let travel = self.extremes();
            let vmax = k[..k.len() - 1].iter().map(|p| self.kinematics(p.t).v.abs()).fold(0.0, f64::max);
            let span = (travel.1 - travel.0).max(2e-3);
            let duration = k[k.len() - 1].t - k[0].t;
            (travel, (2.0 * vmax / span).max(2.0 * std::f64::consts::PI / duration))
        })
    }

    /// First and last sample times.
    pub fn span(&self) -> (f64, f64) {
        (self.knots[0].t, self.knots[self.knots.len() - 1].t)
    }

    /// Lowest and highest `s` of the spline: its samples and any turning point inside a piece.
    fn extremes(&self) -> (f64, f64) {
        let (mut lo, mut hi) = self.knots.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), k| (l.min(k.s), h.max(k.s)));
        for pair in self.knots.windows(2) {
            let [k0, k1] = [pair[0], pair[1]];
            let h = k1.t - k0.t;
            // s'(t) on the piece is a quadratic in u = (t - t_i): find its roots inside.
            let (m0, m1) = (k0.m, k1.m);
            let a = (m1 - m0) / (2.0 * h);
            let b = m0;
            let c = (k1.s - k0.s) / h - h * (2.0 * m0 + m1) / 6.0;
            let roots: Vec<f64> = if a.abs() < 1e-300 {
                if b.abs() > 0.0 { vec![-c / b] } else { vec![] }
            } else {
                let d = b * b - 4.0 * a * c;
                if d < 0.0 { vec![] } else { vec![(-b + d.sqrt()) / (2.0 * a), (-b - d.sqrt()) / (2.0 * a)] }
            };
            for u in roots.into_iter().filter(|u| *u > 0.0 && *u < h) {
                let v = self.kinematics(k0.t + u).s;
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        (lo, hi)
    }

    #[inline]
    fn piece(&self, t: f64) -> usize {
        let k = &self.knots;
        let last = k.len() - 2;
        if let Some(inv_h) = self.uniform {
            let guess = (t - k[0].t) * inv_h;
            if !(guess >= 0.0) {
                return 0;
            }
            // The knots are i h only to rounding: step to the piece that holds t. (`as` truncates:
            // the floor of a guess from 0, without the call to `floor` a baseline x86-64 build makes;
            // to a signed integer, whose saturation costs fewer instructions than an unsigned one's.)
            let mut i = (guess as i64 as usize).min(last);
            if t < k[i].t && i > 0 {
                i -= 1;
            } else if i < last && t >= k[i + 1].t {
                i += 1;
            }
            return i;
        }
        match k.binary_search_by(|x| x.t.partial_cmp(&t).expect("finite times")) {
            Ok(i) => i.min(last),
            Err(0) => 0,
            Err(i) => (i - 1).min(last),
        }
    }
}

/// Second derivatives of the natural cubic spline through `(t, s)` (Thomas' algorithm), the
/// right-hand side eliminated in place of the result (a road's spline has 65,000 knots).
fn natural_second_derivatives(t: &[f64], s: &[f64], mut diag: Vec<f64>) -> Vec<f64> {
    let n = t.len();
    // Interior equations: h_{i-1} m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_i m_{i+1} = 6 (d_i - d_{i-1}).
    let h = |i: usize| t[i + 1] - t[i];
    let mut m = vec![0.0; n];
    // Every value the elimination reads is written first (`diag[i]` for `i` in `1..n - 1`).
    diag.resize(n, 0.0);
    let mut d_before = (s[1] - s[0]) / h(0);
    for i in 1..n - 1 {
        let d = (s[i + 1] - s[i]) / h(i);
        diag[i] = 2.0 * (h(i - 1) + h(i));
        m[i] = 6.0 * (d - d_before);
        d_before = d;
    }
    for i in 2..n - 1 {
        let w = h(i - 1) / diag[i - 1];
        diag[i] -= w * h(i - 1);
        m[i] -= w * m[i - 1];
    }
    for i in (1..n - 1).rev() {
        let next = if i + 1 < n - 1 { h(i) * m[i + 1] } else { 0.0 };
        m[i] = (m[i] - next) / diag[i];
    }
    m
}

impl Excitation for Tabulated {
    fn kinematics(&self, t: f64) -> Kinematics {
        let i = self.piece(t);
        let [k0, k1]: [Knot; 2] = self.knots[i..i + 2].try_into().expect("a piece has two knots");
        let (t0, t1) = (k0.t, k1.t);
        let h = t1 - t0;
        // One division a call (none on equal spacing): a road asks this of every wheel at every stage.
        let inv_h = self.uniform.unwrap_or_else(|| 1.0 / h);
        let (a, b) = ((t1 - t) * inv_h, (t - t0) * inv_h);
        let (m0, m1) = (k0.m, k1.m);
        let (s0, s1) = (k0.s, k1.s);
        let h_6 = h * (1.0 / 6.0);
        let s = a * s0 + b * s1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h_6;
        let v = (s1 - s0) * inv_h + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * h_6;
        let acc = a * m0 + b * m1;
        Kinematics { s, v, a: acc }
    }

    fn travel(&self) -> (f64, f64) {
        self.scales().0
    }

    fn rate_scale(&self) -> f64 {
        self.scales().1
    }

    fn describe(&self) -> String {
        let (t0, t1) = self.span();
        format!("tabulated motion of {} samples over {:.4} s", self.knots.len(), t1 - t0)
    }

    fn validate(&self) -> Result<(), Error> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::excitation::Sine;

    #[test]
    fn a_densely_sampled_sine_is_followed_with_its_derivatives() {
        let sine = Sine { frequency: 2.0, amplitude: 0.025 };
        let t: Vec<f64> = (0..=2000).map(|i| i as f64 * 0.5e-3).collect();
        let s: Vec<f64> = t.iter().map(|t| sine.kinematics(*t).s).collect();
        let table = Tabulated::new(t, s).unwrap();
        for k in 100..900 {
            let t = k as f64 * 1.0123e-3;
            let (a, b) = (table.kinematics(t), sine.kinematics(t));
            assert!((a.s - b.s).abs() < 1e-10, "s at {t}");
            assert!((a.v - b.v).abs() < 1e-7, "v at {t}");
            assert!((a.a - b.a).abs() < 1e-3 * 4.0, "a at {t}: {} {}", a.a, b.a);
        }
        let (lo, hi) = table.travel();
        assert!((lo + 0.025).abs() < 1e-9 && (hi - 0.025).abs() < 1e-9, "{lo} {hi}");
    }

    #[test]
    fn velocity_and_acceleration_are_the_spline_s_derivatives() {
        let t = vec![0.0, 0.1, 0.25, 0.3, 0.5, 0.55];
        let s = vec![0.0, 0.01, -0.005, 0.002, 0.02, 0.018];
        let table = Tabulated::new(t, s.clone()).unwrap();
        assert!((table.kinematics(0.25).s + 0.005).abs() < 1e-15);
        for t in [0.05, 0.2, 0.26, 0.4, 0.52] {
            let h = 1e-6;
            let (p, m, k) = (table.kinematics(t + h), table.kinematics(t - h), table.kinematics(t));
            assert!(((p.s - m.s) / (2.0 * h) - k.v).abs() < 1e-6);
            assert!(((p.v - m.v) / (2.0 * h) - k.a).abs() < 1e-4);
        }
        // Continuous acceleration across a knot (C2).
        let (l, r) = (table.kinematics(0.3 - 1e-12), table.kinematics(0.3 + 1e-12));
        assert!((l.a - r.a).abs() < 1e-6);
    }

    #[test]
    fn malformed_tables_are_refused() {
        assert!(Tabulated::new(vec![0.0, 1.0, 2.0], vec![0.0; 3]).unwrap_err().to_string().contains("at least 4"));
        assert!(Tabulated::new(vec![0.0, 1.0, 1.0, 2.0], vec![0.0; 4]).unwrap_err().to_string().contains("time must increase"));
        assert!(Tabulated::new(vec![0.0, 1.0, 2.0, 3.0], vec![0.0, f64::NAN, 0.0, 0.0]).unwrap_err().to_string().contains("sample 1"));
    }
}
