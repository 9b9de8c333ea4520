//! The bias-augmented Kalman filter kernel: one filter on the state
//! [x y vx vy | biases…], F = blockdiag(F_cv, I), measurement rows that touch the position
//! and one sensor's bias block.
//!
//! Hand-written (not nalgebra's dynamic matrices) because every update must avoid
//! allocation and exploit the structure: a prediction only changes the rows and columns of
//! the 4 kinematic states, and an update is a rank-2 correction. The update is the Joseph
//! form, (I − KH)P(I − KH)ᵀ + KRKᵀ, expanded as P − KMᵀ − MKᵀ + KSKᵀ with M = PHᵀ
//! (the same matrix for any gain K, and symmetric by construction); P is re-symmetrised
//! after each step.

/// A measurement row pair: `z = H x + v`, H given sparsely (column, value) per row.
#[derive(Debug, Clone, PartialEq)]
pub struct Row2 {
    /// Columns touched and their coefficients, for the x row and the y row.
    pub h: [Vec<(usize, f64)>; 2],
}

/// Result of an update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Update {
    /// Used; the normalised innovation squared.
    Used(f64),
    /// Rejected by the gate; the normalised innovation squared.
    Gated(f64),
    /// Innovation covariance not invertible (or not finite).
    Singular,
}

/// The augmented filter.
#[derive(Debug, Clone, PartialEq)]
pub struct AugmentedKf {
    n: usize,
    /// State.
    pub x: Vec<f64>,
    /// Covariance, row-major n×n.
    pub p: Vec<f64>,
    /// The columns of M = P Hᵀ and of the gain K of the last update (scratch, kept so an
    /// update allocates nothing).
    m0: Vec<f64>,
    m1: Vec<f64>,
    k0: Vec<f64>,
    k1: Vec<f64>,
    /// The columns of K S.
    ks0: Vec<f64>,
    ks1: Vec<f64>,
    /// K interleaved, n × 2 row-major, for [`AugmentedKf::gain`].
    k: Vec<f64>,
}

impl AugmentedKf {
    /// A filter of `n` states (the first 4 kinematic) with state `x0` and diagonal
    /// covariance `var0`.
    pub fn new(x0: Vec<f64>, var0: &[f64]) -> Self {
        let n = x0.len();
        let mut p = vec![0.0; n * n];
        for (i, v) in var0.iter().enumerate().take(n) {
            p[i * n + i] = *v;
        }
        AugmentedKf {
            n,
            x: x0,
            p,
            m0: vec![0.0; n],
            m1: vec![0.0; n],
            k0: vec![0.0; n],
            k1: vec![0.0; n],
            ks0: vec![0.0; n],
            ks1: vec![0.0; n],
            k: vec![0.0; 2 * n],
        }
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the filter has no state.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Covariance element.
    #[inline]
    pub fn cov(&self, i: usize, j: usize) -> f64 {
        self.p[i * self.n + j]
    }

    /// Predicts by `dt` seconds with white-noise acceleration of σ `sigma_accel`.
    pub fn predict(&mut self, dt: f64, sigma_accel: f64) {
        if dt <= 0.0 || !dt.is_finite() {
            return;
        }
        let n = self.n;
        self.x[0] += dt * self.x[2];
        self.x[1] += dt * self.x[3];
        // rows 0, 1 ← F rows: row0 += dt·row2, row1 += dt·row3 (all columns)
        for j in 0..n {
            self.p[j] += dt * self.p[2 * n + j];
            self.p[n + j] += dt * self.p[3 * n + j];
        }
        // columns 0, 1 likewise (all rows), completing F P Fᵀ
        for i in 0..n {
            self.p[i * n] += dt * self.p[i * n + 2];
            self.p[i * n + 1] += dt * self.p[i * n + 3];
        }
        let q = sigma_accel * sigma_accel;
        let (t2, t3, t4) = (dt * dt, dt * dt * dt, dt * dt * dt * dt);
        for (a, b) in [(0usize, 2usize), (1, 3)] {
            self.p[a * n + a] += t4 / 4.0 * q;
            self.p[a * n + b] += t3 / 2.0 * q;
            self.p[b * n + a] += t3 / 2.0 * q;
            self.p[b * n + b] += t2 * q;
        }
    }

    /// Updates with `z` (2 values), the sparse rows of H and R (2×2, row-major); rejects the
    /// measurement if its normalised innovation squared exceeds `gate_chi2`.
    ///
    /// Every element is computed by the same operations in the same order as the textbook
    /// loops (so the result does not depend on how the loops are laid out); the columns of
    /// M and K are kept apart (`m0`, `m1`, `k0`, `k1`), and the n × n correction and the
    /// symmetrisation are one walk over the upper triangle with no index arithmetic per
    /// element.
    pub fn update(&mut self, z: [f64; 2], h: &Row2, r: [[f64; 2]; 2], gate_chi2: f64) -> Update {
        let n = self.n;
        // M = P Hᵀ (n×2) from the non-zero columns of H only, ν = z − Hx
        let mut nu = [z[0], z[1]];
        for (k, (hk, mk)) in h.h.iter().zip([&mut self.m0, &mut self.m1]).enumerate() {
            for &(j, v) in hk {
                nu[k] -= v * self.x[j];
            }
            for (row, out) in self.p.chunks_exact(n).zip(mk.iter_mut()) {
                let mut s = 0.0;
                for &(j, v) in hk {
                    s += row[j] * v;
                }
                *out = s;
            }
        }
        // S = H M + R
        let mut s = r;
        for (k, hk) in h.h.iter().enumerate() {
            for (l, ml) in [&self.m0, &self.m1].into_iter().enumerate() {
                for &(j, v) in hk {
                    s[k][l] += v * ml[j];
                }
            }
        }
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        if !(det.is_finite() && det > 0.0) {
            return Update::Singular;
        }
        let si = [
            [s[1][1] / det, -s[0][1] / det],
            [-s[1][0] / det, s[0][0] / det],
        ];
        let d2 = nu[0] * (si[0][0] * nu[0] + si[0][1] * nu[1])
            + nu[1] * (si[1][0] * nu[0] + si[1][1] * nu[1]);
        if !d2.is_finite() {
            return Update::Singular;
        }
        if d2 > gate_chi2 {
            return Update::Gated(d2);
        }
        // K = M S⁻¹, x ← x + K ν
        for ((((x, k), k0), k1), (&m0, &m1)) in self
            .x
            .iter_mut()
            .zip(self.k.chunks_exact_mut(2))
            .zip(self.k0.iter_mut())
            .zip(self.k1.iter_mut())
            .zip(self.m0.iter().zip(&self.m1))
        {
            *k0 = m0 * si[0][0] + m1 * si[1][0];
            *k1 = m0 * si[0][1] + m1 * si[1][1];
            k[0] = *k0;
            k[1] = *k1;
            *x += *k0 * nu[0] + *k1 * nu[1];
        }
        // Joseph form: P − K Mᵀ − M Kᵀ + K S Kᵀ, then each off-diagonal pair replaced by
        // its mean, in one walk over the upper triangle. With D = −K Mᵀ − M Kᵀ + K S Kᵀ,
        // D_ij and D_ji share −(Kᵢ·Mⱼ) − (Mᵢ·Kⱼ) bit for bit (negation is exact and rounding
        // symmetric); they differ only in (KS)ᵢ·Kⱼ against (KS)ⱼ·Kᵢ.
        for ((((ks0, ks1), &k0), &k1), _) in self
            .ks0
            .iter_mut()
            .zip(self.ks1.iter_mut())
            .zip(&self.k0)
            .zip(&self.k1)
            .zip(0..n)
        {
            *ks0 = k0 * s[0][0] + k1 * s[1][0];
            *ks1 = k0 * s[0][1] + k1 * s[1][1];
        }
        let (k0, k1, m0, m1) = (&self.k0, &self.k1, &self.m0, &self.m1);
        let (ks0, ks1) = (&self.ks0, &self.ks1);
        for i in 0..n {
            let (top, below) = self.p.split_at_mut((i + 1) * n);
            let Some(row) = top.chunks_exact_mut(n).last() else {
                break;
            };
            let (Some(&ki0), Some(&ki1), Some(&mi0), Some(&mi1), Some(&ksi0), Some(&ksi1)) = (
                k0.get(i),
                k1.get(i),
                m0.get(i),
                m1.get(i),
                ks0.get(i),
                ks1.get(i),
            ) else {
                break;
            };
            let (diagonal, upper) = row.split_at_mut(i + 1);
            if let Some(pii) = diagonal.last_mut() {
                *pii +=
                    -(ki0 * mi0 + ki1 * mi1) - (mi0 * ki0 + mi1 * ki1) + (ksi0 * ki0 + ksi1 * ki1);
            }
            let j0 = i + 1;
            for ((((pij, row_j), (&kj0, &kj1)), (&mj0, &mj1)), (&ksj0, &ksj1)) in upper
                .iter_mut()
                .zip(below.chunks_exact_mut(n))
                .zip(k0[j0..].iter().zip(&k1[j0..]))
                .zip(m0[j0..].iter().zip(&m1[j0..]))
                .zip(ks0[j0..].iter().zip(&ks1[j0..]))
            {
                let Some(pji) = row_j.get_mut(i) else {
                    continue;
                };
                let e = -(ki0 * mj0 + ki1 * mj1) - (mi0 * kj0 + mi1 * kj1);
                let dij = e + (ksi0 * kj0 + ksi1 * kj1);
                let dji = e + (ksj0 * ki0 + ksj1 * ki1);
                let a = 0.5 * ((*pij + dij) + (*pji + dji));
                *pij = a;
                *pji = a;
            }
        }
        Update::Used(d2)
    }

    /// The gain K (n × 2, row-major: `k[i * 2 + c]`) of the last update that was used; what
    /// a caller needs to carry the sensitivity of the state to quantities that entered the
    /// measurements (x̂⁺ = x̂ + K ν, so ∂x̂⁺ = (I − K H) ∂x̂ + K ∂z).
    pub fn gain(&self) -> &[f64] {
        &self.k
    }

    /// The covariance block of states `idx` (row-major).
    pub fn block(&self, idx: &[usize]) -> Vec<f64> {
        let mut out = Vec::with_capacity(idx.len() * idx.len());
        for &i in idx {
            for &j in idx {
                out.push(self.cov(i, j));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// The same step with nalgebra's dense matrices and the textbook Joseph form.
    fn reference(
        x: &DVector<f64>,
        p: &DMatrix<f64>,
        z: [f64; 2],
        h: &DMatrix<f64>,
        r: &DMatrix<f64>,
    ) -> (DVector<f64>, DMatrix<f64>) {
        let s = h * p * h.transpose() + r;
        let k = p * h.transpose() * s.try_inverse().unwrap();
        let nu = DVector::from_vec(z.to_vec()) - h * x;
        let ikh = DMatrix::identity(x.len(), x.len()) - &k * h;
        (
            x + &k * nu,
            &ikh * p * ikh.transpose() + &k * r * k.transpose(),
        )
    }

    #[test]
    fn matches_textbook_joseph_update_and_prediction() {
        let n = 10;
        let x0: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let var0: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let mut f = AugmentedKf::new(x0.clone(), &var0);
        f.predict(4.0, 0.3);
        let mut p = DMatrix::from_diagonal(&DVector::from_vec(var0));
        let mut fm = DMatrix::identity(n, n);
        fm[(0, 2)] = 4.0;
        fm[(1, 3)] = 4.0;
        let mut q = DMatrix::zeros(n, n);
        q.view_mut((0, 0), (4, 4))
            .copy_from(&crate::estimate::cv::process_noise(4.0, 0.3));
        p = &fm * p * fm.transpose() + q;
        let x = &fm * DVector::from_vec(x0);
        for i in 0..n {
            for j in 0..n {
                assert!((f.cov(i, j) - p[(i, j)]).abs() < 1e-9);
            }
        }
        let rows = Row2 {
            h: [
                vec![(0, 1.0), (5, 0.5), (7, -2.0)],
                vec![(1, 1.0), (6, 0.3), (9, 1.5)],
            ],
        };
        let mut hm = DMatrix::zeros(2, n);
        for (k, row) in rows.h.iter().enumerate() {
            for &(j, v) in row {
                hm[(k, j)] = v;
            }
        }
        let r = DMatrix::from_row_slice(2, 2, &[4.0, 1.0, 1.0, 9.0]);
        let (xr, pr) = reference(&x, &p, [3.0, -2.0], &hm, &r);
        assert!(matches!(
            f.update([3.0, -2.0], &rows, [[4.0, 1.0], [1.0, 9.0]], f64::INFINITY),
            Update::Used(_)
        ));
        for i in 0..n {
            assert!((f.x[i] - xr[i]).abs() < 1e-9);
            for j in 0..n {
                assert!((f.cov(i, j) - pr[(i, j)]).abs() < 1e-9);
                assert_eq!(f.cov(i, j), f.cov(j, i));
            }
        }
        assert!(matches!(
            f.update([1e6, 1e6], &rows, [[4.0, 0.0], [0.0, 4.0]], 25.0),
            Update::Gated(_)
        ));
        assert_eq!(
            f.update([f64::NAN, 0.0], &rows, [[4.0, 0.0], [0.0, 4.0]], 25.0),
            Update::Singular
        );
    }

    /// The update as first written: a dense n × n Joseph correction, then a separate
    /// symmetrisation pass. The structured update must give the same bits.
    fn dense_update(x: &mut [f64], p: &mut [f64], z: [f64; 2], h: &Row2, r: [[f64; 2]; 2]) {
        let n = x.len();
        let mut m = vec![0.0; 2 * n];
        let mut k = vec![0.0; 2 * n];
        let mut nu = [z[0], z[1]];
        for c in 0..2 {
            for &(j, v) in &h.h[c] {
                nu[c] -= v * x[j];
            }
            for i in 0..n {
                let mut s = 0.0;
                for &(j, v) in &h.h[c] {
                    s += p[i * n + j] * v;
                }
                m[i * 2 + c] = s;
            }
        }
        let mut s = r;
        for c in 0..2 {
            for l in 0..2 {
                for &(j, v) in &h.h[c] {
                    s[c][l] += v * m[j * 2 + l];
                }
            }
        }
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        let si = [
            [s[1][1] / det, -s[0][1] / det],
            [-s[1][0] / det, s[0][0] / det],
        ];
        for i in 0..n {
            let (m0, m1) = (m[i * 2], m[i * 2 + 1]);
            k[i * 2] = m0 * si[0][0] + m1 * si[1][0];
            k[i * 2 + 1] = m0 * si[0][1] + m1 * si[1][1];
        }
        for i in 0..n {
            x[i] += k[i * 2] * nu[0] + k[i * 2 + 1] * nu[1];
        }
        for i in 0..n {
            let (ki0, ki1) = (k[i * 2], k[i * 2 + 1]);
            let (mi0, mi1) = (m[i * 2], m[i * 2 + 1]);
            let ks0 = ki0 * s[0][0] + ki1 * s[1][0];
            let ks1 = ki0 * s[0][1] + ki1 * s[1][1];
            for j in 0..n {
                let (kj0, kj1) = (k[j * 2], k[j * 2 + 1]);
                let (mj0, mj1) = (m[j * 2], m[j * 2 + 1]);
                p[i * n + j] +=
                    -(ki0 * mj0 + ki1 * mj1) - (mi0 * kj0 + mi1 * kj1) + (ks0 * kj0 + ks1 * kj1);
            }
        }
        for i in 0..n {
            for j in i + 1..n {
                let a = 0.5 * (p[i * n + j] + p[j * n + i]);
                p[i * n + j] = a;
                p[j * n + i] = a;
            }
        }
    }

    #[test]
    fn gives_the_bits_of_the_dense_update() {
        // 4 states + 3 radars of 6 terms + 2 ADS-B terms, radar and ADS-B rows in turn
        let n = 4 + 18 + 2;
        let x0: Vec<f64> = (0..n).map(|i| 0.1 * i as f64).collect();
        let var0: Vec<f64> = (0..n).map(|i| 1.0 + 0.37 * i as f64).collect();
        let mut f = AugmentedKf::new(x0.clone(), &var0);
        let (mut x, mut p) = (x0, f.p.clone());
        for step in 0..60 {
            let t = step as f64;
            let rows = if step % 3 == 2 {
                Row2 {
                    h: [vec![(0, 1.0), (22, 1.0)], vec![(1, 1.0), (23, 1.0)]],
                }
            } else {
                let off = 4 + 6 * (step % 3);
                let row = |k: usize| {
                    let mut r = vec![(k, 1.0)];
                    r.extend((0..6).map(|b| (off + b, (t * 0.3 + (k * 6 + b) as f64).sin())));
                    r
                };
                Row2 {
                    h: [row(0), row(1)],
                }
            };
            f.predict(1.5, 0.4);
            let mut g = AugmentedKf::new(x.clone(), &[]);
            g.p = p.clone();
            g.predict(1.5, 0.4);
            p = g.p.clone();
            x = g.x.clone();
            let z = [x[0] + (t * 1.7).cos() * 30.0, x[1] + (t * 0.9).sin() * 30.0];
            let r = [[400.0, 35.0], [35.0, 900.0]];
            assert!(matches!(
                f.update(z, &rows, r, f64::INFINITY),
                Update::Used(_)
            ));
            dense_update(&mut x, &mut p, z, &rows, r);
            for (a, b) in f.x.iter().zip(&x).chain(f.p.iter().zip(&p)) {
                assert_eq!(a.to_bits(), b.to_bits(), "step {step}");
            }
        }
    }
}
