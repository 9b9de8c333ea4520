//! The geometric-minus-pressure height difference, fitted from the ADS-B reports that carry
//! both heights, for the radar plots that carry only a pressure height.

/// The geometric-minus-pressure height difference as a straight line in pressure height,
/// d = a + b·h (a QNH-like offset and a temperature deviation, [`crate::sim::scenario::Atmosphere`]),
/// fitted by least squares with exponentially fading weights (time constant
/// [`AtmosphereFit::TAU_S`]) over every ADS-B report with both heights.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct AtmosphereFit {
    t_s: f64,
    w: f64,
    h: f64,
    hh: f64,
    d: f64,
    hd: f64,
}

impl AtmosphereFit {
    /// Fading time constant, s.
    const TAU_S: f64 = 900.0;
    /// Weight (reports) a fit needs.
    const MIN_WEIGHT: f64 = 50.0;

    pub(super) fn add(&mut self, t_s: f64, h: f64, d: f64) {
        if self.w > 0.0 {
            let f = (-(t_s - self.t_s).max(0.0) / Self::TAU_S).exp();
            self.w *= f;
            self.h *= f;
            self.hh *= f;
            self.d *= f;
            self.hd *= f;
        }
        self.t_s = self.t_s.max(t_s);
        // heights in km for conditioning
        let h = h / 1000.0;
        self.w += 1.0;
        self.h += h;
        self.hh += h * h;
        self.d += d;
        self.hd += h * d;
    }

    /// The difference at pressure height `h` (m), if enough reports were fitted.
    pub(super) fn at(&self, h: f64) -> Option<f64> {
        if self.w < Self::MIN_WEIGHT {
            return None;
        }
        let (mh, md) = (self.h / self.w, self.d / self.w);
        let var = self.hh / self.w - mh * mh;
        // levels within 300 m of each other: the offset alone
        let b = if var > 0.09 {
            (self.hd / self.w - mh * md) / var
        } else {
            0.0
        };
        let d = md + b * (h / 1000.0 - mh);
        d.is_finite().then_some(d)
    }
}
