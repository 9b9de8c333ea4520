//! Mode S Comm-B registers that a tracker can use: BDS 5,0, the track and turn report of
//! Enhanced Surveillance (ICAO Annex 10 Vol. III and Doc 9871, table A-2-80), carried raw in
//! I048/250 (and I062/380 for the system tracks).
//!
//! The MB field is 56 bits, bit 1 first (the most significant bit of the first byte):
//!
//! | bits  | field                                   | LSB          | range            |
//! |-------|-----------------------------------------|--------------|------------------|
//! | 1     | roll angle status                       |              |                  |
//! | 2–11  | roll angle, two's complement (2 = sign) | 45/256 °     | −90 … +90 °      |
//! | 12    | true track angle status                 |              |                  |
//! | 13–23 | true track angle, two's complement      | 90/512 °     | −180 … +180 °    |
//! | 24    | ground speed status                     |              |                  |
//! | 25–34 | ground speed                            | 2 kt         | 0 … 2046 kt      |
//! | 35    | track angle rate status                 |              |                  |
//! | 36–45 | track angle rate, two's complement      | 8/256 °/s    | −16 … +16 °/s    |
//! | 46    | true airspeed status                    |              |                  |
//! | 47–56 | true airspeed                           | 2 kt         | 0 … 2046 kt      |
//!
//! Positive roll is right wing down, positive track angle rate a right (clockwise) turn.
//! Hand-written: no maintained crate decodes Comm-B registers from ASTERIX, and the format
//! is five bit fields.

use serde::Serialize;

use super::item::KT_MPS;

const ROLL_LSB_DEG: f64 = 45.0 / 256.0;
const TRACK_LSB_DEG: f64 = 90.0 / 512.0;
const SPEED_LSB_KT: f64 = 2.0;
const RATE_LSB_DEG_S: f64 = 8.0 / 256.0;

/// BDS 5,0: the track and turn report, in SI units; a field is `None` when its status bit
/// says it is not available.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct TrackAndTurn {
    /// Roll angle, rad, right wing down positive.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roll_rad: Option<f64>,
    /// True track angle, rad, from true north clockwise, in [0, 2π).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track_rad: Option<f64>,
    /// Ground speed, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ground_speed_mps: Option<f64>,
    /// Track angle rate, rad/s, clockwise (a right turn) positive.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track_rate_rad_s: Option<f64>,
    /// True airspeed, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub true_airspeed_mps: Option<f64>,
}

/// Bits `from..=to` (1-based, bit 1 the MSB of byte 0) of a 56-bit field.
fn bits(mb: u64, from: u32, to: u32) -> u64 {
    (mb >> (56 - to)) & ((1u64 << (to - from + 1)) - 1)
}

fn signed(v: u64, width: u32) -> i64 {
    let v = v as i64;
    if v >= 1 << (width - 1) {
        v - (1 << width)
    } else {
        v
    }
}

fn field(mb: u64, status: u32, to: u32) -> Option<u64> {
    (bits(mb, status, status) == 1).then(|| bits(mb, status + 1, to))
}

impl TrackAndTurn {
    /// Decodes an MB field known to hold BDS 5,0 (I048/250 names the register).
    pub fn decode(mb: &[u8; 7]) -> Self {
        let mb = mb.iter().fold(0u64, |a, &b| a << 8 | b as u64);
        TrackAndTurn {
            roll_rad: field(mb, 1, 11).map(|v| (signed(v, 10) as f64 * ROLL_LSB_DEG).to_radians()),
            track_rad: field(mb, 12, 23).map(|v| {
                let deg = signed(v, 11) as f64 * TRACK_LSB_DEG;
                deg.rem_euclid(360.0).to_radians()
            }),
            ground_speed_mps: field(mb, 24, 34).map(|v| v as f64 * SPEED_LSB_KT * KT_MPS),
            track_rate_rad_s: field(mb, 35, 45)
                .map(|v| (signed(v, 10) as f64 * RATE_LSB_DEG_S).to_radians()),
            true_airspeed_mps: field(mb, 46, 56).map(|v| v as f64 * SPEED_LSB_KT * KT_MPS),
        }
    }

    /// Encodes to the 56-bit MB field, each value rounded to its LSB and clamped to its
    /// range (a non-finite value is sent as not available).
    pub fn encode(&self) -> [u8; 7] {
        let mut mb = 0u64;
        let mut put = |from: u32, to: u32, v: u64| {
            let w = to - from + 1;
            mb |= (v & ((1u64 << w) - 1)) << (56 - to);
        };
        let q = |v: f64, lsb: f64, lo: i64, hi: i64| ((v / lsb).round() as i64).clamp(lo, hi);
        if let Some(v) = self.roll_rad.filter(|v| v.is_finite()) {
            put(1, 1, 1);
            put(2, 11, q(v.to_degrees(), ROLL_LSB_DEG, -512, 511) as u64);
        }
        if let Some(v) = self.track_rad.filter(|v| v.is_finite()) {
            let deg = (v.to_degrees() + 180.0).rem_euclid(360.0) - 180.0;
            put(12, 12, 1);
            put(13, 23, q(deg, TRACK_LSB_DEG, -1024, 1023) as u64);
        }
        if let Some(v) = self.ground_speed_mps.filter(|v| v.is_finite()) {
            put(24, 24, 1);
            put(25, 34, q(v / KT_MPS, SPEED_LSB_KT, 0, 1023) as u64);
        }
        if let Some(v) = self.track_rate_rad_s.filter(|v| v.is_finite()) {
            put(35, 35, 1);
            put(36, 45, q(v.to_degrees(), RATE_LSB_DEG_S, -512, 511) as u64);
        }
        if let Some(v) = self.true_airspeed_mps.filter(|v| v.is_finite()) {
            put(46, 46, 1);
            put(47, 56, q(v / KT_MPS, SPEED_LSB_KT, 0, 1023) as u64);
        }
        let b = mb.to_be_bytes();
        [b[1], b[2], b[3], b[4], b[5], b[6], b[7]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(s: &str) -> [u8; 7] {
        std::array::from_fn(|i| u8::from_str_radix(&s[2 * i..2 * i + 2], 16).unwrap())
    }

    #[test]
    fn decodes_a_real_register_by_hand() {
        // FF371328BFF4A1 from a real CAT048 feed (VLG3536), worked bit by bit: roll
        // 1111111001 = −7 → −1.23°; track 01110001001 = 905 → 159.08°; ground speed
        // 0010100010 = 162 → 324 kt; rate 1111111110 = −2 → −0.0625 °/s; TAS 0010100001 =
        // 161 → 322 kt
        let t = TrackAndTurn::decode(&hex("FF371328BFF4A1"));
        let deg = |v: Option<f64>| v.unwrap().to_degrees();
        assert!((deg(t.roll_rad) - -7.0 * 45.0 / 256.0).abs() < 1e-9);
        assert!((deg(t.track_rad) - 905.0 * 90.0 / 512.0).abs() < 1e-9);
        assert!((t.ground_speed_mps.unwrap() - 324.0 * KT_MPS).abs() < 1e-9);
        assert!((deg(t.track_rate_rad_s) - -0.0625).abs() < 1e-9);
        assert!((t.true_airspeed_mps.unwrap() - 322.0 * KT_MPS).abs() < 1e-9);
        assert_eq!(t.encode(), hex("FF371328BFF4A1"));
    }

    #[test]
    fn round_trips_within_half_an_lsb_and_keeps_missing_fields_missing() {
        let t = TrackAndTurn {
            roll_rad: Some((-25.3f64).to_radians()),
            track_rad: Some(271.4f64.to_radians()),
            ground_speed_mps: Some(231.7),
            track_rate_rad_s: Some(3.01f64.to_radians()),
            true_airspeed_mps: None,
        };
        let back = TrackAndTurn::decode(&t.encode());
        let d = |a: Option<f64>, b: Option<f64>| (a.unwrap() - b.unwrap()).abs();
        assert!(d(back.roll_rad, t.roll_rad).to_degrees() <= ROLL_LSB_DEG / 2.0 + 1e-9);
        assert!(d(back.track_rad, t.track_rad).to_degrees() <= TRACK_LSB_DEG / 2.0 + 1e-9);
        assert!(d(back.ground_speed_mps, t.ground_speed_mps) <= KT_MPS + 1e-9);
        assert!(
            d(back.track_rate_rad_s, t.track_rate_rad_s).to_degrees()
                <= RATE_LSB_DEG_S / 2.0 + 1e-9
        );
        assert_eq!(back.true_airspeed_mps, None);
        assert_eq!(TrackAndTurn::decode(&[0; 7]), TrackAndTurn::default());
        // out of range clamps instead of wrapping
        let fast = TrackAndTurn {
            track_rate_rad_s: Some(40f64.to_radians()),
            ..Default::default()
        };
        let r = TrackAndTurn::decode(&fast.encode())
            .track_rate_rad_s
            .unwrap();
        assert!((r.to_degrees() - 511.0 * RATE_LSB_DEG_S).abs() < 1e-9);
    }
}
