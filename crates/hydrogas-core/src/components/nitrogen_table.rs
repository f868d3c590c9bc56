//! The nitrogen equation of state (`components::nitrogen`) as the units run
//! it: every step asks for the compressibility excess `a = Z - 1`, the
//! heating number `b` and `c_v / R` several times, and the exact equation
//! costs microseconds an ask. Here the `(rho, T)` plane is cut into tiles,
//! and each tile holds the degree-4 interpolant of the three numbers at its
//! 5 x 5 Chebyshev points, built the first time a run enters it (a run
//! visits a few dozen). Inside the table an ask is a few dozen
//! multiply-adds and agrees with the exact equation to ~1e-8 (tested);
//! outside it the exact equation answers.

use super::nitrogen;
use std::sync::OnceLock;

const NODES: usize = 5;
const TILE_RHO: f64 = 10.0;
const TILE_T: f64 = 10.0;
const T_LO: f64 = 180.0;
const COLUMNS: usize = 80; // 0-800 kg/m^3
const ROWS: usize = 52; // 180-700 K

/// `a`, `b` and their partial derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Properties {
    pub a: f64,
    pub a_by_rho: f64,
    pub a_by_t: f64,
    pub b: f64,
    pub b_by_rho: f64,
    pub b_by_t: f64,
}

/// One tile: for each number, monomial coefficients `c[i][j]` of `u^i w^j`
/// in the tile's own coordinates `u, w` in `[-1, 1]`.
struct Tile {
    rho0: f64,
    t0: f64,
    coeffs: [[[f64; NODES]; NODES]; 3],
}

fn table() -> &'static [OnceLock<Tile>] {
    static TABLE: OnceLock<Vec<OnceLock<Tile>>> = OnceLock::new();
    TABLE.get_or_init(|| (0..COLUMNS * ROWS).map(|_| OnceLock::new()).collect())
}

/// Chebyshev polynomials `T_0..T_4` as monomial coefficients.
const CHEBYSHEV: [[f64; NODES]; NODES] = [
    [1.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0, 0.0],
    [-1.0, 0.0, 2.0, 0.0, 0.0],
    [0.0, -3.0, 0.0, 4.0, 0.0],
    [1.0, 0.0, -8.0, 0.0, 8.0],
];

impl Tile {
    fn build(column: usize, row: usize) -> Tile {
        let rho0 = column as f64 * TILE_RHO;
        let t0 = T_LO + row as f64 * TILE_T;
        // cosines[m][k] = T_m at node k: row 1 holds the nodes themselves.
        let mut cosines = [[0.0; NODES]; NODES];
        for (m, row) in cosines.iter_mut().enumerate() {
            for (k, c) in row.iter_mut().enumerate() {
                *c = (std::f64::consts::PI * m as f64 * (k as f64 + 0.5) / NODES as f64).cos();
            }
        }
        let mut values = [[[0.0; NODES]; NODES]; 3];
        for i in 0..NODES {
            for j in 0..NODES {
                let rho = rho0 + 0.5 * TILE_RHO * (1.0 + cosines[1][i]);
                let t = t0 + 0.5 * TILE_T * (1.0 + cosines[1][j]);
                for (f, number) in nitrogen::numbers(rho, t).into_iter().enumerate() {
                    values[f][i][j] = number;
                }
            }
        }
        let weight = |m: usize| if m == 0 { 1.0 } else { 2.0 };
        let mut coeffs = [[[0.0; NODES]; NODES]; 3];
        for (f, v) in values.iter().enumerate() {
            // Chebyshev coefficients by the discrete cosine sums, then to monomials.
            let mut cheb = [[0.0; NODES]; NODES];
            for (p, row) in cheb.iter_mut().enumerate() {
                for (q, c) in row.iter_mut().enumerate() {
                    let mut sum = 0.0;
                    for i in 0..NODES {
                        for j in 0..NODES {
                            sum += v[i][j] * cosines[p][i] * cosines[q][j];
                        }
                    }
                    *c = sum * weight(p) * weight(q) / (NODES * NODES) as f64;
                }
            }
            for p in 0..NODES {
                for q in 0..NODES {
                    for i in 0..NODES {
                        for j in 0..NODES {
                            coeffs[f][i][j] += cheb[p][q] * CHEBYSHEV[p][i] * CHEBYSHEV[q][j];
                        }
                    }
                }
            }
        }
        Tile { rho0, t0, coeffs }
    }

    fn local(&self, rho: f64, t: f64) -> (f64, f64) {
        ((rho - self.rho0) * (2.0 / TILE_RHO) - 1.0, (t - self.t0) * (2.0 / TILE_T) - 1.0)
    }

    /// The first `K` numbers at `(u, w)`: independent Horner chains, which
    /// the processor runs side by side for little more than the cost of one.
    fn values<const K: usize>(&self, u: f64, w: f64) -> [f64; K] {
        let mut value = [0.0; K];
        for i in (0..NODES).rev() {
            let mut q = [0.0; K];
            for j in (0..NODES).rev() {
                for f in 0..K {
                    q[f] = q[f] * w + self.coeffs[f][i][j];
                }
            }
            for f in 0..K {
                value[f] = value[f] * u + q[f];
            }
        }
        value
    }

    /// `(f, df/du, df/dw)` of the first `K` numbers at `(u, w)`.
    fn values_and_slopes<const K: usize>(&self, u: f64, w: f64) -> [(f64, f64, f64); K] {
        let mut out = [(0.0, 0.0, 0.0); K];
        for i in (0..NODES).rev() {
            let (mut q, mut dq) = ([0.0; K], [0.0; K]);
            for j in (0..NODES).rev() {
                for f in 0..K {
                    dq[f] = dq[f] * w + q[f];
                    q[f] = q[f] * w + self.coeffs[f][i][j];
                }
            }
            for f in 0..K {
                let (value, by_u, by_w) = &mut out[f];
                *by_u = *by_u * u + *value;
                *value = *value * u + q[f];
                *by_w = *by_w * u + dq[f];
            }
        }
        out
    }
}

fn tile(rho: f64, t: f64) -> Option<&'static Tile> {
    let column = (rho * (1.0 / TILE_RHO)).floor();
    let row = ((t - T_LO) * (1.0 / TILE_T)).floor();
    if !(column >= 0.0 && row >= 0.0 && (column as usize) < COLUMNS && (row as usize) < ROWS) {
        return None;
    }
    let (column, row) = (column as usize, row as usize);
    Some(table()[row * COLUMNS + column].get_or_init(|| Tile::build(column, row)))
}

/// `[a, b, c_v / R]` at density `rho` (kg/m^3) and temperature `t` (K).
pub fn numbers(rho: f64, t: f64) -> [f64; 3] {
    match tile(rho, t) {
        Some(tile) => {
            let (u, w) = tile.local(rho, t);
            tile.values::<3>(u, w)
        }
        None => nitrogen::numbers(rho, t),
    }
}

/// Pressure (Pa) at `(rho, t)`, through the table.
pub fn pressure(rho: f64, t: f64) -> f64 {
    nitrogen::pressure_from_excess(rho, t, excess_and_heating(rho, t).0)
}

/// `(a, b)` at `(rho, t)`.
pub fn excess_and_heating(rho: f64, t: f64) -> (f64, f64) {
    match tile(rho, t) {
        Some(tile) => {
            let (u, w) = tile.local(rho, t);
            let [a, b] = tile.values::<2>(u, w);
            (a, b)
        }
        None => nitrogen::excess_and_heating(rho, t),
    }
}

/// `c_v / R` at `(rho, t)`.
pub fn heat_capacity(rho: f64, t: f64) -> f64 {
    numbers(rho, t)[2]
}

/// Everything, with the partial derivatives (by central differences of the
/// exact equation outside the table).
pub fn properties(rho: f64, t: f64) -> Properties {
    match tile(rho, t) {
        Some(tile) => {
            let (u, w) = tile.local(rho, t);
            let (su, sw) = (2.0 / TILE_RHO, 2.0 / TILE_T);
            let [(a, au, aw), (b, bu, bw)] = tile.values_and_slopes::<2>(u, w);
            Properties { a, a_by_rho: au * su, a_by_t: aw * sw, b, b_by_rho: bu * su, b_by_t: bw * sw }
        }
        None => {
            let (a, b) = nitrogen::excess_and_heating(rho, t);
            let (hr, ht) = (1e-6 * rho.max(1e-3), 1e-6 * t);
            let diff = |dr: f64, dt: f64| {
                let (ap, bp) = nitrogen::excess_and_heating(rho + dr, t + dt);
                let (am, bm) = nitrogen::excess_and_heating(rho - dr, t - dt);
                ((ap - am) / (2.0 * (dr + dt)), (bp - bm) / (2.0 * (dr + dt)))
            };
            let (a_by_rho, b_by_rho) = diff(hr, 0.0);
            let (a_by_t, b_by_t) = diff(0.0, ht);
            Properties { a, a_by_rho, a_by_t, b, b_by_rho, b_by_t }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_agrees_with_the_exact_equation() {
        // A deterministic scatter over 1-100 MPa-ish densities and the table's temperatures.
        let mut worst = [0.0_f64; 3];
        for k in 0..4000 {
            let rho = 2.0 + 795.0 * ((k as f64 * 0.618_033_988_75) % 1.0);
            let t = 181.0 + 518.0 * ((k as f64 * 0.414_213_562_37) % 1.0);
            let (a, b) = excess_and_heating(rho, t);
            let (ea, eb) = nitrogen::excess_and_heating(rho, t);
            let cv = heat_capacity(rho, t);
            let ecv = nitrogen::isochoric_heat_capacity(rho, t) / nitrogen::R;
            worst[0] = worst[0].max((a - ea).abs());
            worst[1] = worst[1].max((b / eb - 1.0).abs());
            worst[2] = worst[2].max((cv / ecv - 1.0).abs());
        }
        // ~1e-8 at worst near 180 K and the critical density, 1e-10 above 250 K.
        assert!(worst.iter().all(|w| *w < 3e-8), "{worst:?}");
    }

    #[test]
    fn the_partials_are_those_of_the_interpolant() {
        for (rho, t) in [(117.3, 293.1), (455.5, 201.7), (33.0, 612.0)] {
            let p = properties(rho, t);
            let h = 1e-4;
            let (ap, bp) = excess_and_heating(rho + h, t);
            let (am, bm) = excess_and_heating(rho - h, t);
            assert!(((ap - am) / (2.0 * h) - p.a_by_rho).abs() < 1e-8 * (1.0 + p.a_by_rho.abs()));
            assert!(((bp - bm) / (2.0 * h) - p.b_by_rho).abs() < 1e-8 * (1.0 + p.b_by_rho.abs()));
            let (ap, bp) = excess_and_heating(rho, t + h);
            let (am, bm) = excess_and_heating(rho, t - h);
            assert!(((ap - am) / (2.0 * h) - p.a_by_t).abs() < 1e-8 * (1.0 + p.a_by_t.abs()));
            assert!(((bp - bm) / (2.0 * h) - p.b_by_t).abs() < 1e-8 * (1.0 + p.b_by_t.abs()));
        }
    }
}
