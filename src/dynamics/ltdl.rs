//! Sparse `M = Lᵀ D L` factorisation exploiting branch-induced sparsity (Featherstone, RBDA §6.5): L is unit
//! lower-triangular with non-zeros only where column j is an ancestor of row i, so factorising and solving cost
//! O(n·depth) instead of O(n³). Requires `parent[i] < i`, which [`Model`] guarantees.

use super::Data;
use crate::model::{Model, NONE};

/// Factorises `data.m` into `data.ltdl` (strict lower part: L; diagonal: D). Returns false if a pivot is not
/// positive (M not positive definite).
pub fn factor(model: &Model, data: &mut Data) -> bool {
    let h = &mut data.ltdl;
    h.as_mut_slice().copy_from_slice(data.m.as_slice());
    for k in (0..model.nv).rev() {
        let dk = h[(k, k)];
        if dk.is_nan() || dk <= 0.0 {
            return false;
        }
        let mut i = model.parent[k];
        while i != NONE {
            let a = h[(k, i)] / dk;
            let mut j = i;
            while j != NONE {
                h[(i, j)] -= a * h[(k, j)];
                j = model.parent[j];
            }
            h[(k, i)] = a;
            i = model.parent[i];
        }
    }
    for k in 0..model.nv {
        data.ltdl_dinv[k] = 1.0 / data.ltdl[(k, k)];
    }
    true
}

/// Solves `M x = b` in place with the factor from [`factor`].
pub fn solve_in_place(model: &Model, data: &Data, x: &mut [f64]) {
    let h = &data.ltdl;
    let n = model.nv;
    for i in (0..n).rev() {
        let mut j = model.parent[i];
        while j != NONE {
            x[j] -= h[(i, j)] * x[i];
            j = model.parent[j];
        }
    }
    for i in 0..n {
        x[i] *= data.ltdl_dinv[i];
    }
    for i in 0..n {
        let mut j = model.parent[i];
        while j != NONE {
            x[i] -= h[(i, j)] * x[j];
            j = model.parent[j];
        }
    }
}

/// Writes M⁻¹ into `out` (n×n) column by column.
pub fn inverse(model: &Model, data: &Data, out: &mut nalgebra::DMatrix<f64>) {
    let n = model.nv;
    out.as_mut_slice().fill(0.0);
    for c in 0..n {
        out[(c, c)] = 1.0;
        solve_in_place(model, data, &mut out.as_mut_slice()[c * n..(c + 1) * n]);
    }
}

/// Solves `M x = b` in place for a right-hand side that is non-zero only on `body` and its ancestors (the
/// transpose of a Jacobian row of a point on `body`): the first triangular pass then visits only that chain.
pub fn solve_in_place_chain(model: &Model, data: &Data, x: &mut [f64], body: usize) {
    let n = model.nv;
    let h = data.ltdl.as_slice();
    let parent = &model.parent[..];
    // Lᵀ pass, restricted to the chain (descending indices along it).
    let mut i = body;
    while i != NONE {
        let xi = x[i];
        if xi != 0.0 {
            let mut j = parent[i];
            while j != NONE {
                x[j] -= h[i + j * n] * xi;
                j = parent[j];
            }
        }
        i = parent[i];
    }
    let dinv = &data.ltdl_dinv;
    for i in 0..n {
        x[i] *= dinv[i];
    }
    for i in 0..n {
        let mut acc = x[i];
        let mut j = parent[i];
        while j != NONE {
            acc -= h[i + j * n] * x[j];
            j = parent[j];
        }
        x[i] = acc;
    }
}

/// Solves `X M = B` in place for many right-hand sides at once: `x` is an r×n column-major block whose rows are
/// the right-hand sides (e.g. stacked Jacobian rows J, giving J M⁻¹). Column i of the block (all right-hand
/// sides' i-th entries) is contiguous, so each factor entry is loaded once and applied to every row.
pub fn solve_rows_in_place(model: &Model, data: &Data, x: &mut [f64], r: usize) {
    let n = model.nv;
    debug_assert_eq!(x.len(), r * n);
    let h = data.ltdl.as_slice();
    // Lᵀ pass: for i descending, x_j −= L_ij x_i for every ancestor j.
    for i in (0..n).rev() {
        for &j in model.ancestors_of(i) {
            let l = h[i + j * n];
            if l != 0.0 {
                let (lo, hi) = x.split_at_mut(i * r);
                let xi = &hi[..r];
                let xj = &mut lo[j * r..j * r + r];
                for c in 0..r {
                    xj[c] -= l * xi[c];
                }
            }
        }
    }
    for i in 0..n {
        let d = data.ltdl_dinv[i];
        for v in &mut x[i * r..i * r + r] {
            *v *= d;
        }
    }
    // L pass: for i ascending, x_i −= L_ij x_j for every ancestor j.
    for i in 0..n {
        for &j in model.ancestors_of(i) {
            let l = h[i + j * n];
            if l != 0.0 {
                let (lo, hi) = x.split_at_mut(i * r);
                let xj = &lo[j * r..j * r + r];
                let xi = &mut hi[..r];
                for c in 0..r {
                    xi[c] -= l * xj[c];
                }
            }
        }
    }
}

/// Largest Gram matrix factorised on the stack: two contacts of 3 rows each.
pub const MAX_STACK_GRAM: usize = 6;

/// In-place Cholesky `G = L Lᵀ` of the leading k×k block of a small dense SPD matrix (only its lower triangle is
/// read; the lower triangle is overwritten with L, the upper one left as it is). False if it is not positive
/// definite (`g` is then left unchanged). Used for contact Gram matrices (k ≤ [`MAX_STACK_GRAM`]): the block is
/// copied into a fixed-size (stack) matrix and factorised by `nalgebra::Cholesky`, which allocates nothing; a
/// larger k falls back to a heap copy.
pub fn dense_cholesky_in_place(g: &mut nalgebra::DMatrix<f64>, k: usize) -> bool {
    match k {
        0 => true,
        1 => stack_cholesky::<1>(g),
        2 => stack_cholesky::<2>(g),
        3 => stack_cholesky::<3>(g),
        4 => stack_cholesky::<4>(g),
        5 => stack_cholesky::<5>(g),
        6 => stack_cholesky::<6>(g),
        _ => match g.view((0, 0), (k, k)).clone_owned().cholesky() {
            Some(c) => {
                write_lower(g, c.l_dirty());
                true
            }
            None => false,
        },
    }
}

/// [`dense_cholesky_in_place`] for a K×K block, on the stack.
fn stack_cholesky<const K: usize>(g: &mut nalgebra::DMatrix<f64>) -> bool {
    let a = nalgebra::SMatrix::<f64, K, K>::from_fn(|i, j| if i >= j { g[(i, j)] } else { 0.0 });
    match a.cholesky() {
        Some(c) => {
            write_lower(g, c.l_dirty());
            true
        }
        None => false,
    }
}

/// Copies the lower triangle (with the diagonal) of the square `l` into the leading block of `g`.
fn write_lower<R: nalgebra::Dim, S: nalgebra::storage::Storage<f64, R, R>>(
    g: &mut nalgebra::DMatrix<f64>,
    l: &nalgebra::Matrix<f64, R, R, S>,
) {
    for j in 0..l.ncols() {
        for i in j..l.nrows() {
            g[(i, j)] = l[(i, j)];
        }
    }
}

/// Solves `L Lᵀ x = b` in place (first k entries of `b`) with the factor of [`dense_cholesky_in_place`].
/// Hand-written on purpose: nalgebra's `Cholesky::solve` sums each back-substitution row as one dot product
/// before subtracting it, which rounds differently from this row-by-row subtraction, and every output of the
/// library (DRMSI values, optimised postures, walks) is reproduced bit for bit.
pub fn dense_cholesky_solve(l: &nalgebra::DMatrix<f64>, k: usize, b: &mut [f64]) {
    for i in 0..k {
        let mut s = b[i];
        for p in 0..i {
            s -= l[(i, p)] * b[p];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..k).rev() {
        let mut s = b[i];
        for p in i + 1..k {
            s -= l[(p, i)] * b[p];
        }
        b[i] = s / l[(i, i)];
    }
}
