//! Chebyshev interpolation of a smooth scalar function on an interval, with
//! its accuracy checked where it is built. The static force is one: solving
//! its equilibrium at every sample costs ~190 ns, its interpolant ~20 ns.

/// `f(x) ~ sum'_j c_j T_j(u)`, `u = (2x - hi - lo) / (hi - lo)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Chebyshev {
    lo: f64,
    hi: f64,
    /// `2 / (hi - lo)`: a sample's mapping onto [-1, 1] without a division.
    inv_half_width: f64,
    /// Coefficients, `c_0` already halved.
    coeffs: Vec<f64>,
}

impl Chebyshev {
    /// Interpolates `f` at the `n` Chebyshev points of the first kind on `[lo, hi]`.
    pub fn fit(f: &impl Fn(f64) -> f64, lo: f64, hi: f64, n: usize) -> Self {
        let nodes: Vec<f64> = (0..n).map(|k| (std::f64::consts::PI * (k as f64 + 0.5) / n as f64).cos()).collect();
        let values: Vec<f64> = nodes.iter().map(|u| f(0.5 * (hi + lo) + 0.5 * (hi - lo) * u)).collect();
        let mut coeffs: Vec<f64> = (0..n)
            .map(|j| {
                let sum: f64 = (0..n)
                    .map(|k| values[k] * (std::f64::consts::PI * j as f64 * (k as f64 + 0.5) / n as f64).cos())
                    .sum();
                2.0 * sum / n as f64
            })
            .collect();
        coeffs[0] *= 0.5;
        Chebyshev { lo, hi, inv_half_width: 2.0 / (hi - lo), coeffs }
    }

    /// The smallest interpolant (16, 32, ... up to 1024 points) that agrees with
    /// `f` to `rel_tol` of its largest value at points between the nodes;
    /// `None` if none does (`f` is not smooth enough there).
    pub fn fit_to(f: &impl Fn(f64) -> f64, lo: f64, hi: f64, rel_tol: f64) -> Option<Self> {
        let mut n = 16;
        while n <= 1024 {
            let fit = Self::fit(f, lo, hi, n);
            let checks: Vec<f64> = (0..2 * n + 1).map(|i| lo + (hi - lo) * (i as f64 + 0.37) / (2 * n + 1) as f64).collect();
            let exact: Vec<f64> = checks.iter().map(|x| f(*x)).collect();
            let scale = exact.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE);
            let worst = checks.iter().zip(&exact).fold(0.0_f64, |m, (x, e)| m.max((fit.eval(*x) - e).abs()));
            if worst <= rel_tol * scale {
                // Trailing coefficients far below the tolerance add only work to every evaluation.
                let mut fit = fit;
                while fit.coeffs.len() > 2 && fit.coeffs.last().is_some_and(|c| c.abs() < 0.01 * rel_tol * scale) {
                    fit.coeffs.pop();
                }
                return Some(fit);
            }
            n *= 2;
        }
        None
    }

    /// `f(x)` by Clenshaw's recurrence (x is clamped into the interval).
    pub fn eval(&self, x: f64) -> f64 {
        let u = ((x - 0.5 * (self.hi + self.lo)) * self.inv_half_width).clamp(-1.0, 1.0);
        let (mut b1, mut b2) = (0.0, 0.0);
        for c in self.coeffs[1..].iter().rev() {
            let b0 = c + 2.0 * u * b1 - b2;
            b2 = b1;
            b1 = b0;
        }
        self.coeffs[0] + u * b1 - b2
    }

    pub fn len(&self) -> usize {
        self.coeffs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.coeffs.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_a_polynomial_exactly_and_a_smooth_function_closely() {
        let cubic = |x: f64| 3.0 * x * x * x - x + 2.0;
        let fit = Chebyshev::fit(&cubic, -2.0, 5.0, 8);
        for x in [-2.0, -0.3, 1.0, 4.9] {
            assert!((fit.eval(x) - cubic(x)).abs() < 1e-12 * 400.0);
        }
        let gas = |s: f64| (1.0 / (1.0 + 0.5 * s)).powf(1.35);
        let fit = Chebyshev::fit_to(&gas, -0.9, 0.9, 1e-13).unwrap();
        assert!(fit.len() < 64, "trailing terms dropped: {}", fit.len());
        for i in 0..=1000 {
            let x = -0.9 + 1.8 * i as f64 / 1000.0;
            assert!((fit.eval(x) - gas(x)).abs() < 1e-12, "{x}");
        }
    }

    #[test]
    fn refuses_what_it_cannot_fit() {
        assert!(Chebyshev::fit_to(&|x: f64| x.abs().sqrt(), -1.0, 1.0, 1e-14).is_none());
    }
}
