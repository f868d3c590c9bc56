//! Dense LU factorisation with partial pivoting for the small fixed-size
//! systems of the stage equations. The matrices are a few rows wide, so a
//! plain Doolittle loop the compiler can unroll beats any BLAS call.

/// An LU factorisation `P A = L U` stored in place, with the row
/// permutation as a gather (`(P b)_i = b[perm[i]]`) and `U`'s diagonal
/// inverted: a solve is then multiplies and adds only, its critical path
/// free of the four divisions that otherwise dominate a 4 x 4 solve.
#[derive(Clone, Copy, Debug)]
pub struct Lu<const N: usize> {
    lu: [[f64; N]; N],
    perm: [usize; N],
    inv_diag: [f64; N],
}

impl<const N: usize> Lu<N> {
    /// The factorisation of the identity (storage to factorise into).
    pub fn identity() -> Self {
        Lu { lu: [[0.0; N]; N], perm: std::array::from_fn(|i| i), inv_diag: [1.0; N] }
    }

    /// Factorises `a`; `None` when a pivot is zero or not finite (the step
    /// is then retried smaller, where `I/(h gamma) - J` is better conditioned).
    /// Always inlined, as [`Self::solve`] is: the 5-state system's were calls.
    #[inline(always)]
    pub fn factor(a: [[f64; N]; N]) -> Option<Self> {
        let mut lu = Lu { lu: a, perm: std::array::from_fn(|i| i), inv_diag: [0.0; N] };
        lu.decompose().then_some(lu)
    }

    /// Factorises `diag I - J` (`J` row-major, `N x N`) into `self` in place,
    /// as [`Self::factor`] would, without moving the factors about (a vehicle
    /// factorises a block of every station at every step).
    #[inline(always)]
    pub fn refactor_shifted(&mut self, j: &[f64], diag: f64) -> bool {
        assert_eq!(j.len(), N * N);
        for (r, (row, jr)) in self.lu.iter_mut().zip(j.chunks_exact(N)).enumerate() {
            for (v, x) in row.iter_mut().zip(jr) {
                *v = -x;
            }
            row[r] += diag;
        }
        self.perm = std::array::from_fn(|i| i);
        self.decompose()
    }

    /// Factorises `a` (`N x N` row-major) into `self` in place, as [`Self::factor`] would.
    #[inline(always)]
    pub fn refactor(&mut self, a: &[f64]) -> bool {
        assert_eq!(a.len(), N * N);
        for (row, ar) in self.lu.iter_mut().zip(a.chunks_exact(N)) {
            row.copy_from_slice(ar);
        }
        self.perm = std::array::from_fn(|i| i);
        self.decompose()
    }

    /// Factorises `a` into `self` in place, as [`Self::factor`] would.
    #[inline(always)]
    pub fn refactor_matrix(&mut self, a: [[f64; N]; N]) -> bool {
        self.lu = a;
        self.perm = std::array::from_fn(|i| i);
        self.decompose()
    }

    /// LU in place of what `self.lu` holds, `perm` the identity on entry.
    /// Up to [`UNROLLED`] rows, each elimination step is its own instance
    /// ([`eliminate`]): its loops' bounds are then constants and unroll fully
    /// (the one loop over `k` left their bounds to run time and cost as much
    /// again in counting and bounds checks). The same operations in the same
    /// order either way.
    #[inline(always)]
    fn decompose(&mut self) -> bool {
        let Lu { lu: a, perm, inv_diag } = self;
        if N <= UNROLLED {
            macro_rules! steps {
                ($($k:literal)*) => {
                    $( if $k < N && !eliminate::<N, $k>(a, perm, inv_diag) { return false; } )*
                };
            }
            steps!(0 1 2 3 4 5 6 7);
            return true;
        }
        for k in 0..N {
            if !eliminate_at(a, perm, inv_diag, k) {
                return false;
            }
        }
        true
    }

    /// Solves `A x = b` in place. Always inlined: six a step, and a call
    /// costs as much as the solve (the 5-state system's were not inlined).
    /// Up to [`UNROLLED`] rows each row's substitution is its own instance, as in
    /// [`Self::decompose`]: loops of constant bounds, unrolled.
    #[inline(always)]
    pub fn solve(&self, b: &mut [f64; N]) {
        let mut x: [f64; N] = std::array::from_fn(|i| b[self.perm[i]]);
        if N <= UNROLLED {
            macro_rules! rows {
                ($($i:literal)*; $($r:literal)*) => {
                    $( if $i < N { forward_row::<N, $i>(&self.lu, &mut x); } )*
                    $( if $r < N { backward_row::<N, $r>(&self.lu, &self.inv_diag, &mut x); } )*
                };
            }
            rows!(1 2 3 4 5 6 7; 7 6 5 4 3 2 1 0);
        } else {
            for i in 0..N {
                for j in 0..i {
                    x[i] -= self.lu[i][j] * x[j];
                }
            }
            for i in (0..N).rev() {
                for j in i + 1..N {
                    x[i] -= self.lu[i][j] * x[j];
                }
                x[i] *= self.inv_diag[i];
            }
        }
        *b = x;
    }
}

/// The largest [`Lu`] whose factorisation and solve are unrolled step by step.
const UNROLLED: usize = 8;

/// Step `K` of the elimination of an `N x N` matrix, [`eliminate_at`] with the step known to
/// the compiler (its loops then have constant bounds). A `K` past the matrix does nothing (the
/// unrolled callers name eight steps whatever `N`).
#[inline(always)]
fn eliminate<const N: usize, const K: usize>(a: &mut [[f64; N]; N], perm: &mut [usize; N], inv_diag: &mut [f64; N]) -> bool {
    K >= N || eliminate_at(a, perm, inv_diag, K)
}

/// Step `k` of the elimination of an `N x N` matrix: the pivot in column `k` below the
/// diagonal, the rows swapped, the multipliers and the update of the trailing block; false
/// when the pivot is zero or not finite.
#[inline(always)]
fn eliminate_at<const N: usize>(a: &mut [[f64; N]; N], perm: &mut [usize; N], inv_diag: &mut [f64; N], k: usize) -> bool {
    let mut p = k;
    let mut best = a[k][k].abs();
    for (i, row) in a.iter().enumerate().skip(k + 1) {
        if row[k].abs() > best {
            best = row[k].abs();
            p = i;
        }
    }
    if !(best > 0.0 && best.is_finite()) {
        return false;
    }
    if p != k {
        a.swap(k, p);
        perm.swap(k, p);
    }
    let inv = 1.0 / a[k][k];
    inv_diag[k] = inv;
    let (head, tail) = a.split_at_mut(k + 1);
    let pivot = &head[k];
    for row in tail.iter_mut() {
        let l = row[k] * inv;
        row[k] = l;
        for j in k + 1..N {
            row[j] -= l * pivot[j];
        }
    }
    true
}

/// Forward substitution of row `I` (`L` unit lower triangular): `x_I -= sum_{j<I} L_Ij x_j`, in order.
#[inline(always)]
fn forward_row<const N: usize, const I: usize>(lu: &[[f64; N]; N], x: &mut [f64; N]) {
    if I >= N {
        return;
    }
    for j in 0..I {
        x[I] -= lu[I][j] * x[j];
    }
}

/// Back substitution of row `I`: `x_I = (x_I - sum_{j>I} U_Ij x_j) / U_II`, the sum in order.
#[inline(always)]
fn backward_row<const N: usize, const I: usize>(lu: &[[f64; N]; N], inv_diag: &[f64; N], x: &mut [f64; N]) {
    if I >= N {
        return;
    }
    for j in I + 1..N {
        x[I] -= lu[I][j] * x[j];
    }
    x[I] *= inv_diag[I];
}

/// An LU factorisation with partial pivoting of a square matrix whose size
/// is known at run time (row-major), for the blocks of a structured stage
/// matrix and the static solve of a vehicle; as [`Lu`], with `U`'s diagonal inverted.
#[derive(Clone, Debug, Default)]
pub struct DenseLu {
    n: usize,
    lu: Vec<f64>,
    perm: Vec<usize>,
    inv_diag: Vec<f64>,
}

impl DenseLu {
    /// Factorises the `n x n` matrix `a` (row-major); `None` when a pivot is zero or not finite.
    pub fn factor(a: Vec<f64>, n: usize) -> Option<Self> {
        let mut lu = DenseLu::default();
        lu.lu = a;
        lu.refactor(n).then_some(lu)
    }

    /// The matrix to factorise, `n x n` row-major: fill it, then [`Self::refactor`].
    pub fn matrix(&mut self, n: usize) -> &mut [f64] {
        self.lu.resize(n * n, 0.0);
        &mut self.lu[..n * n]
    }

    /// Factorises in place what [`Self::matrix`] holds; false when a pivot is zero or not finite.
    pub fn refactor(&mut self, n: usize) -> bool {
        self.n = n;
        self.perm.clear();
        self.perm.extend(0..n);
        self.inv_diag.resize(n, 0.0);
        let (a, perm, inv_diag) = (&mut self.lu, &mut self.perm, &mut self.inv_diag);
        assert_eq!(a.len(), n * n);
        for k in 0..n {
            let mut p = k;
            let mut best = a[k * n + k].abs();
            for i in k + 1..n {
                let v = a[i * n + k].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return false;
            }
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
                perm.swap(k, p);
            }
            let inv = 1.0 / a[k * n + k];
            inv_diag[k] = inv;
            for i in k + 1..n {
                let l = a[i * n + k] * inv;
                a[i * n + k] = l;
                if l != 0.0 {
                    for j in k + 1..n {
                        a[i * n + j] -= l * a[k * n + j];
                    }
                }
            }
        }
        true
    }

    /// Solves `A x = b` in place (without allocating up to 16 rows).
    pub fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        if n > 16 {
            let mut x: Vec<f64> = self.perm.iter().map(|&p| b[p]).collect();
            self.substitute(&mut x);
            b.copy_from_slice(&x);
            return;
        }
        let mut buf = [0.0; 16];
        let x = &mut buf[..n];
        for (v, &p) in x.iter_mut().zip(&self.perm) {
            *v = b[p];
        }
        self.substitute(x);
        b.copy_from_slice(x);
    }

    fn substitute(&self, x: &mut [f64]) {
        let n = self.n;
        for i in 0..n {
            let row = &self.lu[i * n..i * n + i];
            let s: f64 = row.iter().zip(&x[..i]).map(|(l, v)| l * v).sum();
            x[i] -= s;
        }
        for i in (0..n).rev() {
            let row = &self.lu[i * n + i + 1..(i + 1) * n];
            let s: f64 = row.iter().zip(&x[i + 1..]).map(|(u, v)| u * v).sum();
            x[i] = (x[i] - s) * self.inv_diag[i];
        }
    }
}

/// An LU factorisation of a block whose size is known at run time, in the
/// fixed-size (unrolled) [`Lu`] for the sizes a vehicle's stations have
/// (2: a linear element or a hull in heave; 4: a hull in heave and pitch;
/// 6 and 7: a unit of 4 or 5 states with its wheel),
/// in [`DenseLu`] otherwise.
#[derive(Clone, Debug)]
pub enum BlockLu {
    Two(Lu<2>),
    Four(Lu<4>),
    Six(Lu<6>),
    Seven(Lu<7>),
    Any(DenseLu),
}

impl Default for BlockLu {
    fn default() -> Self {
        BlockLu::Any(DenseLu::default())
    }
}

fn square<const N: usize>(a: &[f64]) -> [[f64; N]; N] {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i * N + j]))
}

impl BlockLu {
    /// Storage for the factors of an `n x n` block (the fixed sizes' own variant).
    pub fn of_size(n: usize) -> Self {
        match n {
            2 => BlockLu::Two(Lu::identity()),
            4 => BlockLu::Four(Lu::identity()),
            6 => BlockLu::Six(Lu::identity()),
            7 => BlockLu::Seven(Lu::identity()),
            _ => BlockLu::default(),
        }
    }

    /// Factorises the `n x n` row-major `a` into `self`; false when singular. A fixed size
    /// already in its variant is factorised in place (a vehicle's hull, at every step).
    pub fn refactor(&mut self, a: &[f64], n: usize) -> bool {
        match (n, &mut *self) {
            (2, BlockLu::Two(lu)) => return lu.refactor(a),
            (4, BlockLu::Four(lu)) => return lu.refactor(a),
            (6, BlockLu::Six(lu)) => return lu.refactor(a),
            (7, BlockLu::Seven(lu)) => return lu.refactor(a),
            _ => {}
        }
        let done = match n {
            2 => Lu::factor(square::<2>(a)).map(BlockLu::Two),
            4 => Lu::factor(square::<4>(a)).map(BlockLu::Four),
            6 => Lu::factor(square::<6>(a)).map(BlockLu::Six),
            7 => Lu::factor(square::<7>(a)).map(BlockLu::Seven),
            _ => {
                let mut lu = match std::mem::take(self) {
                    BlockLu::Any(lu) => lu,
                    _ => DenseLu::default(),
                };
                lu.matrix(n).copy_from_slice(a);
                lu.refactor(n).then_some(BlockLu::Any(lu))
            }
        };
        match done {
            Some(lu) => {
                *self = lu;
                true
            }
            None => false,
        }
    }

    /// Factorises `diag I - J` (`J` `n x n` row-major) into `self`, the
    /// fixed sizes in place (the same factors as [`Self::refactor`] of the
    /// shifted matrix); false when singular.
    pub fn refactor_shifted(&mut self, j: &[f64], diag: f64, n: usize) -> bool {
        fn fixed<const N: usize>(this: &mut BlockLu, j: &[f64], diag: f64, wrap: fn(Lu<N>) -> BlockLu, get: fn(&mut BlockLu) -> Option<&mut Lu<N>>) -> bool {
            if get(this).is_none() {
                *this = wrap(Lu::identity());
            }
            get(this).expect("just made").refactor_shifted(j, diag)
        }
        match n {
            2 => fixed::<2>(self, j, diag, BlockLu::Two, |b| if let BlockLu::Two(lu) = b { Some(lu) } else { None }),
            4 => fixed::<4>(self, j, diag, BlockLu::Four, |b| if let BlockLu::Four(lu) = b { Some(lu) } else { None }),
            6 => fixed::<6>(self, j, diag, BlockLu::Six, |b| if let BlockLu::Six(lu) = b { Some(lu) } else { None }),
            7 => fixed::<7>(self, j, diag, BlockLu::Seven, |b| if let BlockLu::Seven(lu) = b { Some(lu) } else { None }),
            _ => {
                let a: Vec<f64> = (0..n * n).map(|k| if k % (n + 1) == 0 { -j[k] + diag } else { -j[k] }).collect();
                self.refactor(&a, n)
            }
        }
    }

    /// Solves in place.
    #[inline]
    pub fn solve(&self, b: &mut [f64]) {
        fn fixed<const N: usize>(lu: &Lu<N>, b: &mut [f64]) {
            let x: &mut [f64; N] = b.try_into().expect("one value a row");
            lu.solve(x);
        }
        match self {
            BlockLu::Two(lu) => fixed(lu, b),
            BlockLu::Four(lu) => fixed(lu, b),
            BlockLu::Six(lu) => fixed(lu, b),
            BlockLu::Seven(lu) => fixed(lu, b),
            BlockLu::Any(lu) => lu.solve(b),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 4.0]];
        let x_true = [1.0, -2.0, 0.5];
        let mut b = [0.0; 3];
        for i in 0..3 {
            b[i] = (0..3).map(|j| a[i][j] * x_true[j]).sum();
        }
        Lu::factor(a).unwrap().solve(&mut b);
        for i in 0..3 {
            assert!((b[i] - x_true[i]).abs() < 1e-14, "{b:?}");
        }
    }

    #[test]
    fn the_run_time_sized_lu_solves_as_the_fixed_one() {
        let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 4.0]];
        let flat: Vec<f64> = a.iter().flatten().copied().collect();
        let mut b = [1.0, -2.0, 0.5];
        let mut c = b;
        Lu::factor(a).unwrap().solve(&mut b);
        DenseLu::factor(flat, 3).unwrap().solve(&mut c);
        for i in 0..3 {
            assert!((b[i] - c[i]).abs() < 1e-15);
        }
        assert!(DenseLu::factor(vec![1.0, 2.0, 2.0, 4.0], 2).is_none());
    }

    #[test]
    fn block_lu_of_every_size_solves_as_the_dense_one() {
        for n in [2, 3, 6, 7, 9] {
            let a: Vec<f64> = (0..n * n).map(|k| if k % (n + 1) == 0 { 4.0 + k as f64 * 0.01 } else { ((k * 7) % 5) as f64 * 0.3 - 0.6 }).collect();
            let b: Vec<f64> = (0..n).map(|i| i as f64 - 1.5).collect();
            let (mut x, mut y) = (b.clone(), b.clone());
            DenseLu::factor(a.clone(), n).unwrap().solve(&mut x);
            let mut lu = BlockLu::default();
            assert!(lu.refactor(&a, n));
            lu.solve(&mut y);
            for i in 0..n {
                assert!((x[i] - y[i]).abs() < 1e-13, "{n}: {x:?} {y:?}");
            }
            // `diag I - J` factorised in place: the same factors as of the matrix formed first.
            let diag = 3.5;
            let j: Vec<f64> = (0..n * n).map(|k| if k % (n + 1) == 0 { diag - a[k] } else { -a[k] }).collect();
            let shifted: Vec<f64> = (0..n * n).map(|k| if k % (n + 1) == 0 { -j[k] + diag } else { -j[k] }).collect();
            let mut z = b.clone();
            let mut lu = BlockLu::default();
            assert!(lu.refactor_shifted(&j, diag, n));
            lu.solve(&mut z);
            let mut w = b.clone();
            let mut formed = BlockLu::default();
            assert!(formed.refactor(&shifted, n));
            formed.solve(&mut w);
            assert_eq!(z, w, "{n}");
        }
    }

    /// A matrix of uniform entries in `[-1, 1)` from a linear congruential generator (no crate).
    fn random_matrix<const N: usize>(seed: &mut u64) -> [[f64; N]; N] {
        std::array::from_fn(|_| {
            std::array::from_fn(|_| {
                *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (*seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
            })
        })
    }

    /// The unrolled factorisation and solve (up to `UNROLLED` rows) and the loops past it
    /// against the run-time sized one (the same pivots and sums), and the solution against `b`.
    fn unrolled_as_dense<const N: usize>() {
        let mut seed = 7 + N as u64;
        for _ in 0..50 {
            let a = random_matrix::<N>(&mut seed);
            let b: [f64; N] = random_matrix::<N>(&mut seed)[0];
            let mut x = b;
            Lu::factor(a).expect("a random matrix is regular").solve(&mut x);
            let mut y = b.to_vec();
            DenseLu::factor(a.iter().flatten().copied().collect(), N).unwrap().solve(&mut y);
            for i in 0..N {
                assert!((x[i] - y[i]).abs() <= 1e-12 * y[i].abs().max(1.0), "{N}: {x:?} {y:?}");
                let res: f64 = (0..N).map(|j| a[i][j] * x[j]).sum::<f64>() - b[i];
                let size: f64 = (0..N).map(|j| (a[i][j] * x[j]).abs()).sum();
                assert!(res.abs() <= 1e-10 * size.max(1.0), "{N}: residual {res}");
            }
        }
    }

    #[test]
    fn the_unrolled_lu_solves_as_the_dense_one_at_every_size() {
        unrolled_as_dense::<1>();
        unrolled_as_dense::<2>();
        unrolled_as_dense::<3>();
        unrolled_as_dense::<4>();
        unrolled_as_dense::<5>();
        unrolled_as_dense::<6>();
        unrolled_as_dense::<7>();
        unrolled_as_dense::<8>();
        unrolled_as_dense::<9>();
        unrolled_as_dense::<12>();
    }

    #[test]
    fn refuses_a_singular_matrix() {
        assert!(Lu::factor([[1.0, 2.0], [2.0, 4.0]]).is_none());
    }
}
