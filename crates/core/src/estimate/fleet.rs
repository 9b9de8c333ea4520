//! The **fleet's** UL: until an aircraft's own UL is known, its reports can be moved by
//! the mean of the ULs of the aircraft that have one, once [`FLEET_MIN_AIRCRAFT`] do, with
//! the latency model's covariance at the spread of the fleet (the predictive σ,
//! s·√(1 + 1/n)). ADS-B installations mostly report late, so the mean takes out the common
//! part of the lag, and the covariance says how far an aircraft of the fleet may be from it
//! — the NACp model's says nothing of latency, and a tracker would take those reports as
//! ten times better than they are.

/// Aircraft with a UL the fleet's UL needs before it is used.
pub const FLEET_MIN_AIRCRAFT: usize = 5;

/// The ULs of the aircraft that have one: count, sum and sum of squares.
#[derive(Debug, Clone, Copy, Default)]
pub struct FleetUl {
    n: usize,
    sum: f64,
    sum2: f64,
}

impl FleetUl {
    /// An aircraft's UL, in place of its `old` one if it had one.
    pub fn set(&mut self, old: Option<f64>, ul: f64) {
        match old {
            Some(o) => {
                self.sum -= o;
                self.sum2 -= o * o;
            }
            None => self.n += 1,
        }
        self.sum += ul;
        self.sum2 += ul * ul;
    }

    /// Mean UL and the predictive σ of a new aircraft's, s.
    pub fn estimate(&self) -> Option<(f64, f64)> {
        if self.n < FLEET_MIN_AIRCRAFT {
            return None;
        }
        let n = self.n as f64;
        let mean = self.sum / n;
        let var = ((self.sum2 - n * mean * mean) / (n - 1.0)).max(0.0);
        let sigma = (var * (1.0 + 1.0 / n)).sqrt();
        (mean.is_finite() && sigma.is_finite()).then_some((mean, sigma))
    }
}
