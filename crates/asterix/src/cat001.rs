//! CAT001, legacy monoradar target reports (EUROCONTROL ASTERIX Part 2a, edition 1.2; the
//! structure is the same in 1.1–1.4). Two UAPs, chosen per record by I001/020 TYP: plots
//! ([`Cat001PlotRecord`]) and tracks ([`Cat001TrackRecord`]). A record without I001/010
//! takes the data source of the record before it in the same block (Part 2a, 2.3.1), which
//! [`super::Decoder`] carries over ([`super::DecodedRecord::source`]).
//!
//! Random field sequencing (RFS, FRN 21 of plots and FRN 20 of tracks) is not read: a record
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
use super::error::EncodeError;
use super::framing::{Format, ItemDef, Uap};
use super::item::{
    DataSourceId, Extents, Further, Item, NM_M, TURN_RAD, asterix_record, be, field, fixed, put_be,
    q_angle, q_unsigned,
};

const fn d(name: &'static str, format: Format) -> Option<ItemDef> {
    Some(ItemDef { name, format })
}

/// The CAT001 plot UAP (I001/020 TYP = 0), FRN 1–21.
pub static UAP_PLOT: [Option<ItemDef>; 21] = [
    d("I001/010", Format::Fixed(2)),
    d("I001/020", Format::Extended),
    d("I001/040", Format::Fixed(4)),
    d("I001/070", Format::Fixed(2)),
    d("I001/090", Format::Fixed(2)),
    d("I001/130", Format::RepetitiveFx),
    d("I001/141", Format::Fixed(2)),
    d("I001/050", Format::Fixed(2)),
    d("I001/120", Format::Fixed(1)),
    d("I001/131", Format::Fixed(1)),
    d("I001/080", Format::Fixed(2)),
    d("I001/100", Format::Fixed(4)),
    d("I001/060", Format::Fixed(2)),
    d("I001/030", Format::RepetitiveFx),
    d("I001/150", Format::Fixed(1)),
    None,
    None,
    None,
    None,
    d("I001/SP", Format::Explicit),
    None, // RFS (random field sequencing): not read
];

/// The CAT001 track UAP (I001/020 TYP = 1), FRN 1–22.
pub static UAP_TRACK: [Option<ItemDef>; 22] = [
    d("I001/010", Format::Fixed(2)),
    d("I001/020", Format::Extended),
    d("I001/161", Format::Fixed(2)),
    d("I001/040", Format::Fixed(4)),
    d("I001/042", Format::Fixed(4)),
    d("I001/200", Format::Fixed(4)),
    d("I001/070", Format::Fixed(2)),
    d("I001/090", Format::Fixed(2)),
    d("I001/141", Format::Fixed(2)),
    d("I001/130", Format::RepetitiveFx),
    d("I001/131", Format::Fixed(1)),
    d("I001/120", Format::Fixed(1)),
    d("I001/170", Format::Extended),
    d("I001/210", Format::RepetitiveFx),
    d("I001/050", Format::Fixed(2)),
    d("I001/080", Format::Fixed(2)),
    d("I001/100", Format::Fixed(4)),
    d("I001/060", Format::Fixed(2)),
    d("I001/030", Format::RepetitiveFx),
    d("I001/SP", Format::Explicit),
    None, // RFS (random field sequencing): not read
    d("I001/150", Format::Fixed(1)),
];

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

asterix_record! {
    /// A CAT001 plot.
    pub struct Cat001PlotRecord: category 1, uap UAP_PLOT {
        1 "I010" /// Data source identifier.
        i010: DataSourceId,
        2 "I020" /// Target report descriptor.
        i020: TargetReportDescriptor,
        3 "I040" /// Measured position (polar).
        i040: MeasuredPolar,
        4 "I070" /// Mode 3/A code.
        i070: Mode3A,
        5 "I090" /// Mode C code as a flight level.
        i090: FlightLevel,
        7 "I141" /// Truncated time of day.
        i141: TruncatedTime,
    }
}

asterix_record! {
    /// A CAT001 track.
    pub struct Cat001TrackRecord: category 1, uap UAP_TRACK {
        1 "I010" /// Data source identifier.
        i010: DataSourceId,
        2 "I020" /// Target report descriptor.
        i020: TargetReportDescriptor,
        3 "I161" /// Track plot number.
        i161: TrackPlotNumber,
        4 "I040" /// Measured position (polar).
        i040: MeasuredPolar,
        6 "I200" /// Calculated track velocity (polar).
        i200: PolarVelocity,
        7 "I070" /// Mode 3/A code.
        i070: Mode3A,
        8 "I090" /// Mode C code as a flight level.
        i090: FlightLevel,
        9 "I141" /// Truncated time of day.
        i141: TruncatedTime,
    }
}

/// I001/020 target report descriptor (extended; the first two extents are typed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct TargetReportDescriptor {
    /// Number of octets received (an encoder writes at least this many).
    pub extents: u8,
    /// TYP: 0 plot, 1 track.
    pub typ: u8,
    /// SIM: 1 simulated.
    pub sim: u8,
    /// SSR/PSR: 0 no detection, 1 sole primary, 2 sole SSR, 3 combined.
    pub ssr_psr: u8,
    /// ANT: 0 antenna 1, 1 antenna 2.
    pub ant: u8,
    /// SPI: special position identification.
    pub spi: u8,
    /// RAB: 1 report from a field monitor.
    pub rab: u8,
    /// TST: 1 test target (extent 1).
    pub tst: u8,
    /// DS1/DS2: 0 default, 1 unlawful interference (7500), 2 radio failure (7600),
    /// 3 emergency (7700).
    pub ds1_ds2: u8,
    /// ME: military emergency.
    pub me: u8,
    /// MI: military identification.
    pub mi: u8,
    /// Further extents, kept raw (FX cleared).
    #[serde(skip_serializing_if = "Further::is_empty")]
    pub further: Further,
}

impl Item for TargetReportDescriptor {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let e = Extents::read(bytes)?;
        let (a, b) = (e.get(0), e.get(1));
        Ok(TargetReportDescriptor {
            extents: e.len as u8,
            typ: field(a, 7, 1) as u8,
            sim: field(a, 6, 1) as u8,
            ssr_psr: field(a, 4, 2) as u8,
            ant: field(a, 3, 1) as u8,
            spi: field(a, 2, 1) as u8,
            rab: field(a, 1, 1) as u8,
            tst: field(b, 7, 1) as u8,
            ds1_ds2: field(b, 5, 2) as u8,
            me: field(b, 4, 1) as u8,
            mi: field(b, 3, 1) as u8,
            further: Further::of(&e, 2),
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let mut o = vec![
            (self.typ & 1) << 7
                | (self.sim & 1) << 6
                | (self.ssr_psr & 3) << 4
                | (self.ant & 1) << 3
                | (self.spi & 1) << 2
                | (self.rab & 1) << 1,
            (self.tst & 1) << 7 | (self.ds1_ds2 & 3) << 5 | (self.me & 1) << 4 | (self.mi & 1) << 3,
        ];
        o.extend_from_slice(self.further.as_slice());
        Extents::write(&o, self.extents as usize, out);
        Ok(())
    }
}

/// LSB of I001/040 RHO: 1/128 NM.
pub const RHO_LSB_M: f64 = NM_M / 128.0;
/// LSB of I001/040 THETA: 360°/2¹⁶.
pub const THETA_LSB_RAD: f64 = TURN_RAD / 65536.0;

/// I001/040 measured position: slant range and azimuth from the radar.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct MeasuredPolar {
    /// Slant range, LSB 1/128 NM (14.47 m), below 512 NM.
    pub rho_m: f64,
    /// Azimuth from north, clockwise, LSB 360°/2¹⁶, in `[0, 2π)`.
    pub theta_rad: f64,
}

impl Item for MeasuredPolar {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<4>(bytes)?);
        Ok(MeasuredPolar {
            rho_m: field(v, 16, 16) as f64 * RHO_LSB_M,
            theta_rad: field(v, 0, 16) as f64 * THETA_LSB_RAD,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let rho = q_unsigned("I001/040", "rho_m", self.rho_m, RHO_LSB_M, 16)?;
        let theta = q_angle("I001/040", "theta_rad", self.theta_rad, THETA_LSB_RAD, 16)?;
        put_be(out, rho << 16 | theta, 4);
        Ok(())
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
        let raw = q_unsigned("I001/141", "truncated_s", t, TRUNCATED_TIME_LSB_S, 17)? & 0xFFFF;
        put_be(out, raw, 2);
        Ok(())
    }
}

/// I001/161 track/plot number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct TrackPlotNumber {
    /// The number, 0–65535.
    pub number: u16,
}

impl Item for TrackPlotNumber {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        Ok(TrackPlotNumber {
            number: be(&fixed::<2>(bytes)?) as u16,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        put_be(out, u64::from(self.number), 2);
        Ok(())
    }
}

/// LSB of I001/200 ground speed: 2⁻¹⁴ NM/s.
pub const SPEED_LSB_MPS: f64 = NM_M / 16384.0;

/// I001/200 calculated track velocity in polar coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PolarVelocity {
    /// Ground speed, LSB 2⁻¹⁴ NM/s (0.113 m/s).
    pub ground_speed_mps: f64,
    /// Heading from north, clockwise, LSB 360°/2¹⁶.
    pub heading_rad: f64,
}

impl Item for PolarVelocity {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<4>(bytes)?);
        Ok(PolarVelocity {
            ground_speed_mps: field(v, 16, 16) as f64 * SPEED_LSB_MPS,
            heading_rad: field(v, 0, 16) as f64 * THETA_LSB_RAD,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let gs = q_unsigned(
            "I001/200",
            "ground_speed_mps",
            self.ground_speed_mps,
            SPEED_LSB_MPS,
            16,
        )?;
        let hd = q_angle(
            "I001/200",
            "heading_rad",
            self.heading_rad,
            THETA_LSB_RAD,
            16,
        )?;
        put_be(out, gs << 16 | hd, 4);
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
