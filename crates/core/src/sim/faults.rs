//! Drawing the gross faults of a scenario ([`Faults`]) record by record, from their own
//! random stream: with every probability zero nothing is drawn, so a scenario without faults
//! writes exactly the bytes it wrote before faults existed.

use rand::{Rng, RngExt};

use super::scenario::Faults;

/// Wrong Mode S addresses are drawn from this block (no aircraft of a scenario uses it).
const WRONG_ADDRESS_BASE: u32 = 0xF0_0000;

/// The faults of one record.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Draw {
    /// A wrong Mode S address to write instead of the true one.
    pub address: Option<u32>,
    /// Send the record twice.
    pub duplicate: bool,
    /// Move its time stamp back by this much, s.
    pub time_back_s: f64,
    /// Add this to its range, m.
    pub range_jump_m: f64,
    /// Add this to its azimuth, rad.
    pub azimuth_jump_rad: f64,
    /// Write zero ground speed.
    pub zero_ground_speed: bool,
}

impl Draw {
    /// Puts the position jump into a measured range and azimuth.
    pub fn apply_polar(&self, rho_m: &mut f64, theta_rad: &mut f64) {
        *rho_m = (*rho_m + self.range_jump_m).max(0.0);
        *theta_rad = (*theta_rad + self.azimuth_jump_rad).rem_euclid(std::f64::consts::TAU);
    }
}

fn hit(rng: &mut impl Rng, p: f64) -> bool {
    p > 0.0 && rng.random_bool(p.min(1.0))
}

fn sign(rng: &mut impl Rng) -> f64 {
    if rng.random_bool(0.5) { 1.0 } else { -1.0 }
}

impl Faults {
    fn common(&self, rng: &mut impl Rng) -> Draw {
        Draw {
            address: hit(rng, self.wrong_address_probability)
                .then(|| WRONG_ADDRESS_BASE | rng.random_range(0..0x10_0000u32)),
            duplicate: hit(rng, self.duplicate_probability),
            time_back_s: if hit(rng, self.time_back_probability) {
                self.time_back_s
            } else {
                0.0
            },
            ..Draw::default()
        }
    }

    /// The faults of a radar plot.
    pub fn plot(&self, rng: &mut impl Rng) -> Draw {
        if !self.any() {
            return Draw::default();
        }
        let mut d = self.common(rng);
        if hit(rng, self.plot_jump_probability) {
            if rng.random_bool(0.5) {
                d.range_jump_m = sign(rng) * self.plot_jump_range_m;
            } else {
                d.azimuth_jump_rad = sign(rng) * self.plot_jump_azimuth_deg.to_radians();
            }
        }
        d
    }

    /// The faults of an ADS-B report.
    pub fn adsb(&self, rng: &mut impl Rng) -> Draw {
        if !self.any() {
            return Draw::default();
        }
        let mut d = self.common(rng);
        d.zero_ground_speed = hit(rng, self.zero_ground_speed_probability);
        d
    }
}
