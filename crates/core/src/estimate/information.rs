//! The radars' information form, shared by the estimators that fuse per-section evidence
//! into sensor biases ([`super::bias::BiasAccumulator`], [`super::joint::JointAccumulator`]):
//! the normal equations A·b = y over the six terms of every radar seen, grown as radars
//! appear, each section's block added at its radars' place; the solution comes back as
//! [`SensorBias`] per radar, sorted, with the covariance of every term ([`BiasSet`]).
//!
//! Information adds: two sets of sections give the sum of their information, which is
//! what makes per-file results mergeable.

use nalgebra::{DMatrix, DVector};

use super::terms::TIME_TERM;
use survfuse_asterix::item::DataSourceId;

/// The normal equations over every radar's six terms, radars in the order first seen.
#[derive(Debug, Clone, PartialEq)]
pub struct RadarInformation {
    radars: Vec<DataSourceId>,
    count: Vec<usize>,
    /// The information matrix A, (6·n)², in the order of [`Self::radars`].
    pub info: DMatrix<f64>,
    /// The right-hand side y.
    pub rhs: DVector<f64>,
}

impl Default for RadarInformation {
    fn default() -> Self {
        RadarInformation {
            radars: Vec::new(),
            count: Vec::new(),
            info: DMatrix::zeros(0, 0),
            rhs: DVector::zeros(0),
        }
    }
}

impl RadarInformation {
    /// The radars, in the order first seen (the order of the rows).
    pub fn radars(&self) -> &[DataSourceId] {
        &self.radars
    }

    /// The terms: six per radar.
    pub fn terms(&self) -> usize {
        self.radars.len() * 6
    }

    /// The internal index of radar `id`, a new one (rows of zeros) if not seen yet.
    pub fn index(&mut self, id: DataSourceId) -> usize {
        if let Some(i) = self.radars.iter().position(|r| *r == id) {
            return i;
        }
        self.radars.push(id);
        self.count.push(0);
        let m = self.terms();
        self.info = std::mem::replace(&mut self.info, DMatrix::zeros(0, 0)).resize(m, m, 0.0);
        self.rhs = std::mem::replace(&mut self.rhs, DVector::zeros(0)).resize_vertically(m, 0.0);
        self.radars.len() - 1
    }

    /// Counts one section (or trajectory) for each of the radars at internal indices `map`.
    pub fn count(&mut self, map: &[usize]) {
        for &g in map {
            self.count[g] += 1;
        }
    }

    /// A with the gauge of the time offsets fixed: their sum weighted by `weight` (a common
    /// shift of every radar's clock is not observable).
    pub fn gauged(&self, weight: f64) -> DMatrix<f64> {
        let mut c = DVector::<f64>::zeros(self.terms());
        for g in 0..self.radars.len() {
            c[g * 6 + TIME_TERM] = 1.0;
        }
        &self.info + &c * c.transpose() * weight
    }

    /// Every radar's biases from an estimate `est` and its σ `sig` (internal order, SI =
    /// internal × `scale`), time offsets moved to zero mean over the radars if
    /// `zero_mean_time`; sorted by radar.
    pub fn biases(
        &self,
        est: &[f64],
        sig: &[f64],
        scale: &[f64; 6],
        zero_mean_time: bool,
    ) -> Vec<SensorBias> {
        self.sorted()
            .into_iter()
            .map(|g| self.bias(g, est, sig, scale, zero_mean_time))
            .collect()
    }

    /// Every radar's biases from a solution `x` with covariance `cov` (internal order and
    /// units, SI = internal × `scale`), with the covariance reordered by radar.
    pub fn bias_set(
        &self,
        x: &DVector<f64>,
        cov: &DMatrix<f64>,
        scale: &[f64; 6],
        zero_mean_time: bool,
    ) -> BiasSet {
        let m = self.terms();
        let est: Vec<f64> = x.iter().copied().collect();
        let sig: Vec<f64> = (0..m).map(|i| cov[(i, i)].max(0.0).sqrt()).collect();
        let order = self.sorted();
        let biases = order
            .iter()
            .map(|&g| self.bias(g, &est, &sig, scale, zero_mean_time))
            .collect();
        let mut c = vec![0.0; m * m];
        for (a, &ga) in order.iter().enumerate() {
            for (b, &gb) in order.iter().enumerate() {
                for k in 0..6 {
                    for l in 0..6 {
                        c[(a * 6 + k) * m + b * 6 + l] =
                            cov[(ga * 6 + k, gb * 6 + l)] * scale[k] * scale[l];
                    }
                }
            }
        }
        BiasSet {
            biases,
            covariance: c,
        }
    }

    /// The internal indices sorted by radar.
    fn sorted(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.radars.len()).collect();
        order.sort_by_key(|&g| self.radars[g]);
        order
    }

    fn bias(
        &self,
        g: usize,
        est: &[f64],
        sig: &[f64],
        scale: &[f64; 6],
        zero_mean_time: bool,
    ) -> SensorBias {
        let n = self.radars.len();
        let mean_t = if zero_mean_time && n > 0 {
            (0..n).map(|r| est[r * 6 + TIME_TERM]).sum::<f64>() / n as f64
        } else {
            0.0
        };
        let mut e = [0.0; 6];
        let mut s = [0.0; 6];
        for k in 0..6 {
            let v = if zero_mean_time && k == TIME_TERM {
                est[g * 6 + k] - mean_t
            } else {
                est[g * 6 + k]
            };
            e[k] = v * scale[k];
            s[k] = sig[g * 6 + k] * scale[k];
        }
        SensorBias {
            sensor: self.radars[g],
            estimate: e,
            sigma: s,
            trajectories: self.count[g],
        }
    }
}

/// One radar's estimated biases.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorBias {
    /// The radar.
    pub sensor: DataSourceId,
    /// Estimates of the six terms, SI (time offset: zero mean over the radars).
    pub estimate: [f64; 6],
    /// σ of each term.
    pub sigma: [f64; 6],
    /// Trajectories that contributed.
    pub trajectories: usize,
}

/// Every radar's biases with the joint covariance of all their terms (what a quantity that
/// depends on several radars' biases needs for its own uncertainty).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BiasSet {
    /// Per radar, sorted by radar.
    pub biases: Vec<SensorBias>,
    /// Covariance of every term, (6·n)² row-major, radars in the order of `biases`, SI.
    pub covariance: Vec<f64>,
}

impl BiasSet {
    /// A set whose covariance is the diagonal of the terms' σ (no correlations known).
    pub fn diagonal(biases: Vec<SensorBias>) -> Self {
        let m = biases.len() * 6;
        let mut covariance = vec![0.0; m * m];
        for (r, b) in biases.iter().enumerate() {
            for k in 0..6 {
                let i = r * 6 + k;
                covariance[i * m + i] = if b.sigma[k].is_finite() {
                    b.sigma[k] * b.sigma[k]
                } else {
                    0.0
                };
            }
        }
        BiasSet { biases, covariance }
    }

    /// The biases of radar `id`.
    pub fn get(&self, id: DataSourceId) -> Option<&SensorBias> {
        self.biases.iter().find(|b| b.sensor == id)
    }

    /// The variance of Σ g·b over the radars and terms of `g` (radars not in the set count
    /// for nothing).
    pub fn variance_of(&self, g: &[(DataSourceId, [f64; 6])]) -> f64 {
        let m = self.biases.len() * 6;
        if self.covariance.len() != m * m {
            return 0.0;
        }
        let mut v = vec![0.0; m];
        for (id, gr) in g {
            if let Some(r) = self.biases.iter().position(|b| b.sensor == *id) {
                for k in 0..6 {
                    v[r * 6 + k] += gr[k];
                }
            }
        }
        let mut var = 0.0;
        for i in 0..m {
            if v[i] == 0.0 {
                continue;
            }
            for j in 0..m {
                var += v[i] * self.covariance[i * m + j] * v[j];
            }
        }
        var.max(0.0)
    }
}
