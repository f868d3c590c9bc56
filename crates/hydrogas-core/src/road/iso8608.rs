//! A random road of ISO 8608 (1995; 2016): one-sided displacement PSD
//! `G_d(n) = G_d(n_0) (n / n_0)^-2`, `n_0 = 0.1` cycles/m, over the band
//! `n_min..n_max` (0.011-2.83 cycles/m by default), classes A-H by the
//! geometric mean of `G_d(n_0)` in the standard's table (A 16e-6 m^3, each
//! class four times the one before, H 262144e-6 m^3).
//!
//! Generated as a sum of harmonics `h(d) = sum_k A_k cos(2 pi n_k d + phi_k)`
//! at `n_k = k / P` (`P` the profile's period, at least its length) with
//! `A_k^2 / 2` the integral of `G_d` over the harmonic's cell
//! `n_k +- dn / 2` (`dn = 1 / P`) within the band, `A_k = sqrt(2 G_d(n_k) dn)`
//! to within `dn^2 / (8 n_k^2)`, so that the variance `sum A_k^2 / 2` is the
//! integral of `G_d` over the band exactly;
//! the phases `phi_k` uniform on `[0, 2 pi)` from a SplitMix64 stream of the
//! seed (Steele, Lea and Flood, OOPSLA 2014): the same seed, the same road.
//!
//! Evaluating thousands of harmonics at every stage would cost microseconds;
//! the sum is taken once, at `N` (a power of two) equally spaced points
//! `d_j = j P / N` (at least 12 a shortest wavelength) by one inverse FFT
//! (the sum at those points is exactly `Re sum_k X_k e^(2 pi i k j / N)`,
//! `X_k = A_k e^(i phi_k)`), and the road between them is the natural cubic
//! spline through them (`excitation::Tabulated`): between points the spline
//! is within `(2 pi / 12)^4 / 384`, 2e-4, of the shortest harmonic's
//! amplitude. The first 5 m fade in (`w(u) = 10 u^3 - 15 u^4 + 6 u^5`) from
//! the level ground the vehicle stands on; past `P` the road repeats.

use super::{Profile, Road};
use crate::error::Error;
use crate::excitation::{Excitation, Tabulated};
use std::f64::consts::PI;

/// `n_0` (cycles/m).
pub const N0: f64 = 0.1;
/// The classes and their geometric-mean `G_d(n_0)` (m^3).
pub const ISO8608_CLASSES: [(&str, f64); 8] = [
    ("A", 16e-6),
    ("B", 64e-6),
    ("C", 256e-6),
    ("D", 1024e-6),
    ("E", 4096e-6),
    ("F", 16384e-6),
    ("G", 65536e-6),
    ("H", 262144e-6),
];
/// Length (m) over which the road fades in from level ground.
pub const FADE_IN: f64 = 5.0;
/// Points a shortest wavelength, at least.
const POINTS_PER_WAVE: f64 = 12.0;

/// `G_d(n_0)` (m^3) of class `name` (A-H, any case).
pub fn class_gd0(name: &str) -> Result<f64, Error> {
    ISO8608_CLASSES
        .iter()
        .find(|(c, _)| c.eq_ignore_ascii_case(name))
        .map(|(_, g)| *g)
        .ok_or_else(|| Error::parameter("road.class", format!("unknown ISO 8608 class '{name}' (known: A, B, C, D, E, F, G, H)")))
}

#[derive(Clone, Debug, PartialEq)]
pub struct Iso8608 {
    pub gd0: f64,
    pub n_min: f64,
    pub n_max: f64,
    pub seed: u64,
    /// The period `P` (m): at least the length asked for.
    pub period: f64,
    /// `(n_k, A_k, phi_k)` of every harmonic.
    pub harmonics: Vec<(f64, f64, f64)>,
    spline: Tabulated,
}

/// SplitMix64: a 64-bit state advanced by a constant and mixed (Steele et al. 2014).
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform on [0, 1), 53 bits.
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

impl Iso8608 {
    /// The road of `G_d(n_0) = gd0` (m^3) over `n_min..n_max` (cycles/m), at
    /// least `length` (m) long, from `seed`.
    pub fn new(gd0: f64, n_min: f64, n_max: f64, seed: u64, length: f64) -> Result<Self, Error> {
        super::positive("road.gd0", gd0)?;
        super::positive("road.n_min", n_min)?;
        super::positive("road.length", length)?;
        if !(n_max.is_finite() && n_max > n_min) {
            return Err(Error::parameter("road.n_max", format!("must exceed n_min ({n_min}), got {n_max}")));
        }
        if length * n_max > 1e7 {
            return Err(Error::parameter("road.length", format!("{length} m at up to {n_max} cycles/m is too many harmonics")));
        }
        let period = length.max(2.0 / n_min);
        let points = (period * n_max * POINTS_PER_WAVE).ceil().max(64.0) as usize;
        let n = points.next_power_of_two();
        let dn = 1.0 / period;
        let mut rng = SplitMix64(seed);
        let mut harmonics = Vec::new();
        // The spectrum goes straight to its bit-reversed places (the transform's first step),
        // the rest of both arrays left at +0. One more point than the transform's closes the
        // spline's last piece (below).
        let bits = n.trailing_zeros();
        let reversed = |k: usize| k.reverse_bits() >> (usize::BITS - bits);
        let mut re = Vec::with_capacity(n + 1);
        re.resize(n, 0.0);
        // Spent after the transform, the imaginary part is the spline's working storage (n + 1).
        let mut im = Vec::with_capacity(n + 1);
        im.resize(n, 0.0);
        let mut top = 0;
        for k in 1..n / 2 {
            let nk = k as f64 * dn;
            let (lo, hi) = ((nk - 0.5 * dn).max(n_min), (nk + 0.5 * dn).min(n_max));
            if hi <= lo {
                continue;
            }
            // G_d integrated over the harmonic's cell of the band.
            let amp = (2.0 * gd0 * N0 * N0 * (1.0 / lo - 1.0 / hi)).sqrt();
            let phase = 2.0 * PI * rng.uniform();
            harmonics.push((nk, amp, phase));
            re[reversed(k)] = amp * phase.cos();
            im[reversed(k)] = amp * phase.sin();
            top = k;
        }
        // The harmonics lie below `K` (a power of two), so in bit-reversed order only every
        // `g = N / K`-th value can be other than +0, at the start of its block of `g`. A butterfly
        // whose second value is +0 hands on its first twice, to the bit (`a + 0 c = a`; +0 stays
        // +0; no value is -0), so the transform's first `log2 g` passes make each block of `g`
        // its first value over: that copy stands for them (a road of 1 km: 4 of 16 passes).
        let g = n / (top + 1).next_power_of_two().min(n);
        for (rb, ib) in re.chunks_exact_mut(g).zip(im.chunks_exact_mut(g)) {
            let (r0, i0) = (rb[0], ib[0]);
            rb.fill(r0);
            ib.fill(i0);
        }
        butterflies(&mut re, &mut im, 2 * g);
        let step = period / n as f64;
        // One point past the period closes the last piece.
        let d: Vec<f64> = (0..=n).map(|j| j as f64 * step).collect();
        let mut h = re;
        h.push(h[0]);
        let spline = Tabulated::new_with_scratch(d, h, im).map_err(|e| Error::parameter("road", e.to_string()))?;
        Ok(Iso8608 { gd0, n_min, n_max, seed, period, harmonics, spline })
    }

    /// The profile without the fade-in, at any `d >= 0` (periodic in `P`).
    pub fn raw(&self, d: f64) -> Profile {
        // Within the first period (every ride the road was built for) no remainder is needed.
        let d = if d < self.period { d } else { d.rem_euclid(self.period) };
        let k = self.spline.kinematics(d);
        Profile { h: k.s, slope: k.v, curvature: k.a }
    }

    /// The variance (m^2) of the harmonics: `sum A_k^2 / 2`.
    pub fn variance(&self) -> f64 {
        self.harmonics.iter().map(|(_, a, _)| 0.5 * a * a).sum()
    }
}

impl Road for Iso8608 {
    fn at(&self, d: f64) -> Profile {
        if d <= 0.0 {
            return Profile::FLAT;
        }
        let p = self.raw(d);
        if d >= FADE_IN {
            return p;
        }
        // w(u) h(d): the product rule twice.
        let u = d / FADE_IN;
        let w = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        let w1 = 30.0 * u * u * (1.0 - u) * (1.0 - u) / FADE_IN;
        let w2 = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (FADE_IN * FADE_IN);
        Profile { h: w * p.h, slope: w1 * p.h + w * p.slope, curvature: w2 * p.h + 2.0 * w1 * p.slope + w * p.curvature }
    }

    fn shortest_feature(&self) -> f64 {
        1.0 / self.n_max
    }

    fn describe(&self) -> String {
        let class = ISO8608_CLASSES.iter().find(|(_, g)| (*g / self.gd0 - 1.0).abs() < 1e-12).map(|(c, _)| format!("class {c}, "));
        format!("ISO 8608 road ({}G_d(n0) = {:e} m^3, seed {})", class.unwrap_or_default(), self.gd0, self.seed)
    }
}

/// In-place inverse DFT without normalisation, `x_j = sum_k X_k e^(2 pi i k j / N)`,
/// by iterative radix-2 Cooley-Tukey (`N` a power of two).
#[cfg(test)]
fn fft_inverse(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    assert!(n.is_power_of_two() && im.len() == n);
    let bits = n.trailing_zeros();
    for i in 0..n {
        let j = i.reverse_bits() >> (usize::BITS - bits);
        if j > i {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    butterflies(re, im, 2);
}

/// The butterflies of an inverse radix-2 transform in place, from its pass of blocks of
/// `first` on (2 for the whole transform), its input in bit-reversed order.
fn butterflies(re: &mut [f64], im: &mut [f64], first: usize) {
    let n = re.len();
    assert!(n.is_power_of_two() && im.len() == n);
    // Every twiddle from its own sine and cosine (no recurrence drift), worked out once for the
    // last pass: pass `len`'s `k`-th, `e^(2 pi i k / len)`, is the last's `k n / len`-th, and the
    // same number (`2 pi / len` and `2 pi / n` differ by a power of two, so their products with
    // `k` and `k n / len` round alike).
    let angle = 2.0 * PI / n as f64;
    let tw: Vec<(f64, f64)> = (0..n / 2).map(|k| (angle * k as f64).sin_cos()).map(|(s, c)| (c, s)).collect();
    let mut len = first;
    while len <= n {
        let half = len / 2;
        let stride = n / len;
        for (re, im) in re.chunks_exact_mut(len).zip(im.chunks_exact_mut(len)) {
            let ((ra, rb), (ia, ib)) = (re.split_at_mut(half), im.split_at_mut(half));
            for ((((ra, rb), ia), ib), &(c, s)) in ra.iter_mut().zip(rb.iter_mut()).zip(ia.iter_mut()).zip(ib.iter_mut()).zip(tw.iter().step_by(stride)) {
                let (xr, xi) = (*rb * c - *ib * s, *rb * s + *ib * c);
                *rb = *ra - xr;
                *ib = *ia - xi;
                *ra += xr;
                *ia += xi;
            }
        }
        len *= 2;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fft_is_the_direct_sum() {
        let n = 64;
        let x: Vec<(f64, f64)> = (0..n).map(|k| (((k * 7) % 11) as f64 - 5.0, ((k * 3) % 5) as f64)).collect();
        let (mut re, mut im): (Vec<f64>, Vec<f64>) = x.iter().cloned().unzip();
        fft_inverse(&mut re, &mut im);
        for j in 0..n {
            let (mut sr, mut si) = (0.0, 0.0);
            for (k, (a, b)) in x.iter().enumerate() {
                let (s, c) = (2.0 * PI * (k * j) as f64 / n as f64).sin_cos();
                sr += a * c - b * s;
                si += a * s + b * c;
            }
            assert!((sr - re[j]).abs() < 1e-10 && (si - im[j]).abs() < 1e-10, "{j}");
        }
    }

    #[test]
    fn harmonics_carry_the_variance_of_the_class() {
        for class in ["A", "D", "H"] {
            let gd0 = class_gd0(class).unwrap();
            let road = Iso8608::new(gd0, 0.011, 2.83, 7, 1000.0).unwrap();
            // The integral of G_d over the band: G_d(n0) n0^2 (1/n_min - 1/n_max).
            let exact = gd0 * N0 * N0 * (1.0 / 0.011 - 1.0 / 2.83);
            let v = road.variance();
            assert!((v / exact - 1.0).abs() < 1e-9, "{class}: {v} vs {exact}");
            // Each harmonic's amplitude is sqrt(2 G_d(n_k) dn) to within dn^2 / (8 n_k^2) (its cell's integral).
            let dn = 1.0 / road.period;
            for (nk, a, _) in road.harmonics.iter().skip(1).step_by(97) {
                let g = gd0 * (nk / N0).powi(-2);
                assert!((a * a / (2.0 * dn) / g - 1.0).abs() < 0.26 * (dn / nk).powi(2), "{nk}");
            }
            // The profile at its points carries the harmonics' variance (Parseval), and its mean is zero.
            let pts = 1 << 16;
            let step = road.period / pts as f64;
            let (mut s1, mut s2) = (0.0, 0.0);
            for j in 0..pts {
                let h = road.raw(j as f64 * step).h;
                s1 += h;
                s2 += h * h;
            }
            let (mean, var) = (s1 / pts as f64, s2 / pts as f64);
            assert!(mean.abs() < 1e-9 * v.sqrt() * 1e3 && (var / v - 1.0).abs() < 1e-3, "{class}: {mean} {var} {v}");
        }
    }

    #[test]
    fn the_spline_follows_the_sum_of_harmonics_between_its_points() {
        let road = Iso8608::new(class_gd0("C").unwrap(), 0.011, 2.83, 3, 300.0).unwrap();
        let sigma = road.variance().sqrt();
        for i in 0..200 {
            let d = 11.0 + i as f64 * 1.377;
            let direct: f64 = road.harmonics.iter().map(|(n, a, p)| a * (2.0 * PI * n * d + p).cos()).sum();
            assert!((road.raw(d).h - direct).abs() < 1e-3 * sigma, "{d}");
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_road_and_another_seed_another() {
        let a = Iso8608::new(1024e-6, 0.011, 2.83, 42, 500.0).unwrap();
        let b = Iso8608::new(1024e-6, 0.011, 2.83, 42, 500.0).unwrap();
        let c = Iso8608::new(1024e-6, 0.011, 2.83, 43, 500.0).unwrap();
        assert_eq!(a, b);
        assert!((a.at(100.0).h - c.at(100.0).h).abs() > 0.0);
        assert!(class_gd0("z").unwrap_err().to_string().contains("road.class"));
        assert_eq!(a.at(0.0), Profile::FLAT);
    }
}
