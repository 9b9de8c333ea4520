//! CAT001, legacy monoradar target reports (EUROCONTROL ASTERIX Part 2a, edition 1.2; the
//! structure is the same in 1.1–1.4). Two UAPs, chosen per record by I001/020 TYP: plots
//! ([`Cat001PlotRecord`]) and tracks ([`Cat001TrackRecord`]). A record without I001/010
//! takes the data source of the record before it in the same block (Part 2a, 2.3.1), which
//! [`super::Decoder`] carries over ([`super::DecodedRecord::source`]).
//!
//! Random field sequencing (RFS, FRN 21 of both UAPs) is not read: a record
//! that uses it is reported as an error (`undefined_frn`) and the rest of its block skipped.
//!
//! ```
//! use survfuse_asterix::{decode_datagram, Record};
//! // jASTERIX's CAT001 edition 1.1 sample (one plot)
//! let block = [0x01, 0x00, 0x14, 0xFE, 0x00, 0x01, 0x20, 0x3F, 0xB8, 0xB6, 0x7C, 0x0B,
//!              0x63, 0x05, 0xF0, 0xC1, 0x79, 0xC0, 0x6E, 0xB7];
//! let mut records = Vec::new();
//! decode_datagram(&block, |r| records.push(r.record.clone()), |e| panic!("{e}"));
//! let Record::Cat001Plot(p) = &records[0] else { panic!() };
//! assert_eq!(p.i040.unwrap().rho_m / 1852.0, 16312.0 / 128.0);
//! assert_eq!(p.i020.unwrap().ssr_psr, 2);
//! assert_eq!(p.i070.unwrap().mode_3a.to_string(), "5543");
//! ```

use serde::Serialize;

use super::cat048::{FlightLevel, Mode3A};
use super::declare::{asterix_record, item};
use super::error::EncodeError;
use super::framing::Uap;
use super::item::{DataSourceId, Item, NM_M, TURN_RAD, be, fixed, put_be, q};

asterix_record! {
    /// A CAT001 plot.
    pub struct Cat001PlotRecord: category 1 {
        /// Data source identifier.
        1 "I010" i010: DataSourceId,
        /// Target report descriptor.
        2 "I020" i020: TargetReportDescriptor,
        /// Measured position (polar).
        3 "I040" i040: MeasuredPolar,
        /// Mode 3/A code.
        4 "I070" i070: Mode3A,
        /// Mode C code as a flight level.
        5 "I090" i090: FlightLevel,
        /// Truncated time of day.
        7 "I141" i141: TruncatedTime,
    }
    /// The CAT001 plot UAP (I001/020 TYP = 0), FRN 1–21; FRN 21, random field sequencing,
    /// is not read.
    uap UAP_PLOT: [Option<ItemDef>; 21] = "I001" [
        010: 2, 020: fx, 040: 4, 070: 2, 090: 2, 130: rfx, 141: 2,
        050: 2, 120: 1, 131: 1, 080: 2, 100: 4, 060: 2, 030: rfx,
        150: 1, -, -, -, -, SP: ex, -,
    ];
}

asterix_record! {
    /// A CAT001 track.
    pub struct Cat001TrackRecord: category 1 {
        /// Data source identifier.
        1 "I010" i010: DataSourceId,
        /// Target report descriptor.
        2 "I020" i020: TargetReportDescriptor,
        /// Track plot number.
        3 "I161" i161: TrackPlotNumber,
        /// Measured position (polar).
        4 "I040" i040: MeasuredPolar,
        /// Calculated track velocity (polar).
        6 "I200" i200: PolarVelocity,
        /// Mode 3/A code.
        7 "I070" i070: Mode3A,
        /// Mode C code as a flight level.
        8 "I090" i090: FlightLevel,
        /// Truncated time of day.
        9 "I141" i141: TruncatedTime,
    }
    /// The CAT001 track UAP (I001/020 TYP = 1), FRN 1–22; FRN 21, random field sequencing,
    /// is not read.
    uap UAP_TRACK: [Option<ItemDef>; 22] = "I001" [
        010: 2, 020: fx, 161: 2, 040: 4, 042: 4, 200: 4, 070: 2,
        090: 2, 141: 2, 130: rfx, 131: 1, 120: 1, 170: fx, 210: rfx,
        050: 2, 080: 2, 100: 4, 060: 2, 030: rfx, SP: ex, -,
        150: 1,
    ];
}

/// The plot UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP_PLOT
}

/// Whether the record at the start of `data` is a track (I001/020 TYP = 1); `None` if its
/// FSPEC or I001/020 cannot be read. A record without I001/020 (mandatory) reads as a plot.
#[inline]
pub fn is_track(data: &[u8]) -> Option<bool> {
    let first = *data.first()?;
    let mut fspec_len = 1;
    while data.get(fspec_len - 1)? & 1 == 1 {
        fspec_len += 1;
    }
    let mut pos = fspec_len;
    if first & 0x80 != 0 {
        pos += 2;
    }
    if first & 0x40 == 0 {
        return Some(false);
    }
    Some(data.get(pos)? & 0x80 != 0)
}

/// The UAP of the record at the start of `data`.
pub fn uap_of(data: &[u8]) -> &'static Uap {
    if is_track(data) == Some(true) {
        &UAP_TRACK
    } else {
        &UAP_PLOT
    }
}

item! {
    /// I001/020 target report descriptor (extended; the first two extents are typed).
    pub struct TargetReportDescriptor: extended 2, "I001/020" {
        /// TYP: 0 plot, 1 track.
        typ: u8 = code(1: 8),
        /// SIM: 1 simulated.
        sim: u8 = code(1: 7),
        /// SSR/PSR: 0 no detection, 1 sole primary, 2 sole SSR, 3 combined.
        ssr_psr: u8 = code(1: 6/5),
        /// ANT: 0 antenna 1, 1 antenna 2.
        ant: u8 = code(1: 4),
        /// SPI: special position identification.
        spi: u8 = code(1: 3),
        /// RAB: 1 report from a field monitor.
        rab: u8 = code(1: 2),
        /// TST: 1 test target (extent 1).
        tst: u8 = code(2: 8),
        /// DS1/DS2: 0 default, 1 unlawful interference (7500), 2 radio failure (7600),
        /// 3 emergency (7700).
        ds1_ds2: u8 = code(2: 7/6),
        /// ME: military emergency.
        me: u8 = code(2: 5),
        /// MI: military identification.
        mi: u8 = code(2: 4),
    }

    /// LSB of I001/040 RHO: 1/128 NM.
    pub const RHO_LSB_M: f64 = NM_M / 128.0;
    /// LSB of I001/040 THETA: 360°/2¹⁶.
    pub const THETA_LSB_RAD: f64 = TURN_RAD / 65536.0;

    /// I001/040 measured position: slant range and azimuth from the radar.
    pub struct MeasuredPolar: fixed 4, "I001/040" {
        /// Slant range, LSB 1/128 NM (14.47 m), below 512 NM.
        rho_m: f64 = unsigned(32/17, RHO_LSB_M),
        /// Azimuth from north, clockwise, LSB 360°/2¹⁶, in `[0, 2π)`.
        theta_rad: f64 = angle(16/1, THETA_LSB_RAD),
    }

    /// I001/161 track/plot number.
    pub struct TrackPlotNumber: fixed 2, "I001/161" {
        /// The number, 0–65535.
        number: u16 = code(16/1),
    }

    /// LSB of I001/200 ground speed: 2⁻¹⁴ NM/s.
    pub const SPEED_LSB_MPS: f64 = NM_M / 16384.0;

    /// I001/200 calculated track velocity in polar coordinates.
    pub struct PolarVelocity: fixed 4, "I001/200" {
        /// Ground speed, LSB 2⁻¹⁴ NM/s (0.113 m/s).
        ground_speed_mps: f64 = unsigned(32/17, SPEED_LSB_MPS),
        /// Heading from north, clockwise, LSB 360°/2¹⁶.
        heading_rad: f64 = angle(16/1, THETA_LSB_RAD),
    }
}

/// LSB of I001/141: 1/128 s.
pub const TRUNCATED_TIME_LSB_S: f64 = 1.0 / 128.0;
/// The period of I001/141: 2¹⁶ × 1/128 s = 512 s.
pub const TRUNCATED_TIME_PERIOD_S: f64 = 512.0;

/// I001/141 truncated time of day: the time of day modulo 512 s (the 16 least significant
/// bits of a 1/128 s count); the full time comes from CAT002 or the receive time.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct TruncatedTime {
    /// Time of day modulo 512 s, in `[0, 512)`.
    pub truncated_s: f64,
}

impl TruncatedTime {
    /// The full time of day nearest to `near_s` (a time of day known to within ±256 s)
    /// whose remainder modulo 512 s is this one.
    pub fn near(&self, near_s: f64) -> f64 {
        let k = ((near_s - self.truncated_s) / TRUNCATED_TIME_PERIOD_S).round();
        self.truncated_s + k * TRUNCATED_TIME_PERIOD_S
    }
}

impl Item for TruncatedTime {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        Ok(TruncatedTime {
            truncated_s: be(&fixed::<2>(bytes)?) as f64 * TRUNCATED_TIME_LSB_S,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let t = self.truncated_s.rem_euclid(TRUNCATED_TIME_PERIOD_S);
        let raw = q("I001/141", "truncated_s").unsigned(t, TRUNCATED_TIME_LSB_S, 17)? & 0xFFFF;
        put_be(out, raw, 2);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typ_selects_the_uap() {
        // FSPEC: I010, I020; SAC/SIC; I020 with TYP = 1
        assert_eq!(is_track(&[0xC0, 1, 2, 0x80]), Some(true));
        assert_eq!(is_track(&[0xC0, 1, 2, 0x20]), Some(false));
        // no I010: I020 first
        assert_eq!(is_track(&[0x40, 0x80]), Some(true));
        assert_eq!(is_track(&[0xC0, 1]), None);
    }

    #[test]
    fn truncated_time_unwraps_near_a_reference() {
        let t = TruncatedTime { truncated_s: 10.0 };
        assert_eq!(t.near(3.0 * 512.0), 3.0 * 512.0 + 10.0);
        assert_eq!(t.near(3.0 * 512.0 - 5.0), 3.0 * 512.0 + 10.0);
        assert_eq!(t.near(3.0 * 512.0 + 300.0), 4.0 * 512.0 + 10.0);
    }
}
