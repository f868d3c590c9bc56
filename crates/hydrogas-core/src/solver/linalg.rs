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
    /// Factorises `a`; `None` when a pivot is zero or not finite (the step
    /// is then retried smaller, where `I/(h gamma) - J` is better conditioned).
    /// Always inlined, as [`Self::solve`] is: the 5-state system's were calls.
    #[inline(always)]
    pub fn factor(mut a: [[f64; N]; N]) -> Option<Self> {
        let mut perm: [usize; N] = std::array::from_fn(|i| i);
        let mut inv_diag = [0.0; N];
        for k in 0..N {
            let mut p = k;
            let mut best = a[k][k].abs();
            for (i, row) in a.iter().enumerate().skip(k + 1) {
                if row[k].abs() > best {
                    best = row[k].abs();
                    p = i;
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return None;
            }
            if p != k {
                a.swap(k, p);
                perm.swap(k, p);
            }
            let inv = 1.0 / a[k][k];
            inv_diag[k] = inv;
            for i in k + 1..N {
                let l = a[i][k] * inv;
                a[i][k] = l;
                for j in k + 1..N {
                    a[i][j] -= l * a[k][j];
                }
            }
        }
        Some(Lu { lu: a, perm, inv_diag })
    }

    /// Solves `A x = b` in place. Always inlined: six a step, and a call
    /// costs as much as the solve (the 5-state system's were not inlined).
    #[inline(always)]
    pub fn solve(&self, b: &mut [f64; N]) {
        let mut x: [f64; N] = std::array::from_fn(|i| b[self.perm[i]]);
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
        *b = x;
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
    fn refuses_a_singular_matrix() {
        assert!(Lu::factor([[1.0, 2.0], [2.0, 4.0]]).is_none());
    }
}
