//! Making a small dense symmetric Hessian block positive semidefinite (eigenvalue clipping).

use nalgebra::{DMatrix, SymmetricEigen};

/// Replace the symmetric column-major `k x k` block by its projection with every eigenvalue
/// raised to at least `min_eig`. A block that is already positive definite with a Cholesky
/// pivot margin is left as it is (no eigen-decomposition), which is the common case.
/// Returns `false` if the block holds a non-finite value.
pub fn clip_block(block: &mut [f64], k: usize, min_eig: f64) -> bool {
    if !block.iter().all(|v| v.is_finite()) {
        return false;
    }
    if k == 0 {
        return true;
    }
    // Cheap test: Cholesky of B - min_eig I.
    if cholesky_ok(block, k, min_eig) {
        return true;
    }
    let m = DMatrix::from_column_slice(k, k, block);
    let m = (&m + m.transpose()) * 0.5;
    let mut eig = SymmetricEigen::new(m);
    for l in eig.eigenvalues.iter_mut() {
        if *l < min_eig {
            *l = min_eig;
        }
    }
    let r = eig.recompose();
    block.copy_from_slice(r.as_slice());
    true
}

fn cholesky_ok(b: &[f64], k: usize, shift: f64) -> bool {
    let mut l = [0.0f64; 32 * 32];
    if k > 32 {
        return false;
    }
    for j in 0..k {
        let mut d = b[j * k + j] - shift;
        for p in 0..j {
            d -= l[j * 32 + p] * l[j * 32 + p];
        }
        if !(d > 0.0) {
            return false;
        }
        let d = d.sqrt();
        l[j * 32 + j] = d;
        for i in (j + 1)..k {
            let mut s = b[j * k + i];
            for p in 0..j {
                s -= l[i * 32 + p] * l[j * 32 + p];
            }
            l[i * 32 + j] = s / d;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_makes_indefinite_block_psd_and_keeps_pd_block() {
        let mut b = vec![0.0, 1.0, 1.0, 0.0]; // eigenvalues +-1
        assert!(clip_block(&mut b, 2, 1e-8));
        let m = DMatrix::from_column_slice(2, 2, &b);
        let e = SymmetricEigen::new(m).eigenvalues;
        assert!(e.iter().all(|&l| l >= 1e-9));
        assert!((e.max() - 1.0).abs() < 1e-12);
        let mut p = vec![2.0, 0.5, 0.5, 1.0];
        let orig = p.clone();
        assert!(clip_block(&mut p, 2, 1e-8));
        assert_eq!(p, orig);
        let mut bad = vec![f64::NAN, 0.0, 0.0, 1.0];
        assert!(!clip_block(&mut bad, 2, 1e-8));
    }
}
