//! Small dense f64 linear algebra for filter *design* (run once at construction):
//! matrix exponential by scaling-and-squaring of a Taylor series, and Cholesky.
//!
//! Fixed-size `nalgebra::SMatrix` only (no dynamic matrices, whose GEMM path changes the
//! summation order; house-style.md). Every loop has a fixed bound; nothing here panics.

use nalgebra::SMatrix;

/// Largest block size used: the Van Loan matrix of a 4th-order filter is 8×8.
pub const N: usize = 8;
pub type Mat = SMatrix<f64, N, N>;

/// `exp(m)` for a matrix with moderate norm: scale by 2^-s until the 1-norm is ≤ 1/2,
/// sum 24 Taylor terms (truncation < 1e-25 relative), square s times.
/// Returns `None` if the norm is not finite or needs more than 60 squarings.
pub fn expm(m: &Mat) -> Option<Mat> {
    let norm = one_norm(m);
    if !norm.is_finite() {
        return None;
    }
    let mut s = 0u32;
    let mut scaled_norm = norm;
    while scaled_norm > 0.5 {
        scaled_norm *= 0.5;
        s += 1;
        if s > 60 {
            return None;
        }
    }
    let a = m * libm::pow(2.0, -(s as f64));
    let mut term = Mat::identity();
    let mut sum = Mat::identity();
    for k in 1..=24u32 {
        term = (term * a) / (k as f64);
        sum += term;
    }
    for _ in 0..s {
        sum = sum * sum;
    }
    Some(sum)
}

fn one_norm(m: &Mat) -> f64 {
    let mut best = 0.0f64;
    for j in 0..N {
        let mut c = 0.0;
        for i in 0..N {
            c += libm::fabs(m[(i, j)]);
        }
        if c > best || c.is_nan() {
            best = c;
        }
    }
    best
}

/// Lower Cholesky factor of the leading `n`×`n` block of a symmetric matrix.
/// `None` if that block is not numerically positive definite.
pub fn cholesky(a: &Mat, n: usize) -> Option<Mat> {
    let mut l = Mat::zeros();
    for j in 0..n.min(N) {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if d.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) || !d.is_finite() {
            return None;
        }
        let djj = libm::sqrt(d);
        l[(j, j)] = djj;
        for i in (j + 1)..n.min(N) {
            let mut v = a[(i, j)];
            for k in 0..j {
                v -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = v / djj;
        }
    }
    Some(l)
}
