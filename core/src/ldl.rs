//! M x = b for a symmetric positive definite M, by an LDL^T factorisation without pivoting,
//! written once over any scalar with the field operations: `f64` for the trait's fallback and
//! the symbolic scalar with which `dh-model`'s joint-space code records generated forward
//! dynamics (the operations, in this order, are what the generated code performs).

use core::ops::{Div, Mul, Sub, SubAssign};

/// The factorisation `M = L D L^T` in place. `m(i, j)` reads M (only `i >= j` is read); `l`
/// and `ld` (n * n, row-major) receive L below the diagonal and L_ij D_j, `d` (n) receives D;
/// their contents on entry do not matter.
pub fn factor_ldl<S>(
    n: usize,
    m: impl Fn(usize, usize) -> S,
    l: &mut [S],
    ld: &mut [S],
    d: &mut [S],
) where
    S: Clone + Sub<Output = S> + Mul<Output = S> + Div<Output = S> + SubAssign,
{
    for j in 0..n {
        let mut dj = m(j, j);
        for k in 0..j {
            dj -= l[j * n + k].clone() * ld[j * n + k].clone();
        }
        d[j] = dj;
        for i in j + 1..n {
            let mut v = m(i, j);
            for k in 0..j {
                v -= l[i * n + k].clone() * ld[j * n + k].clone();
            }
            ld[i * n + j] = v.clone();
            l[i * n + j] = v / d[j].clone();
        }
    }
}

/// Solves `L D L^T x = b` in place (`b` holds x on return), from [`factor_ldl`]'s `l` and `d`.
pub fn solve_factored<S>(n: usize, l: &[S], d: &[S], b: &mut [S])
where
    S: Clone + Sub<Output = S> + Mul<Output = S> + Div<Output = S> + SubAssign,
{
    // L y = b, D z = y, L^T x = z.
    for i in 0..n {
        for k in 0..i {
            let term = l[i * n + k].clone() * b[k].clone();
            b[i] -= term;
        }
    }
    for i in 0..n {
        b[i] = b[i].clone() / d[i].clone();
    }
    for i in (0..n).rev() {
        for k in i + 1..n {
            let term = l[k * n + i].clone() * b[k].clone();
            b[i] -= term;
        }
    }
}

/// `M x = b` for a matrix of `N` joints, on the stack.
pub fn solve_ldl<const N: usize>(m: &[[f64; N]; N], b: &[f64; N]) -> [f64; N] {
    let mut x = *b;
    let mut l = [[0.0; N]; N];
    let mut ld = [[0.0; N]; N];
    let mut d = [0.0; N];
    factor_ldl(
        N,
        |i, j| m[i][j],
        l.as_flattened_mut(),
        ld.as_flattened_mut(),
        &mut d,
    );
    solve_factored(N, l.as_flattened(), &d, &mut x);
    x
}

#[cfg(test)]
mod tests {
    use super::solve_ldl;

    #[test]
    fn solves_a_hand_factored_system() {
        // M = L D L^T with L = [[1, 0, 0], [0.5, 1, 0], [-1, 2, 1]], D = diag(4, 2, 3).
        let m = [[4.0, 2.0, -4.0], [2.0, 3.0, 2.0], [-4.0, 2.0, 15.0]];
        let x = [1.0, -2.0, 0.5];
        let b: [f64; 3] = core::array::from_fn(|i| (0..3).map(|j| m[i][j] * x[j]).sum());
        let solved = solve_ldl(&m, &b);
        for i in 0..3 {
            assert!((solved[i] - x[i]).abs() < 1e-14, "{solved:?}");
        }
    }
}
