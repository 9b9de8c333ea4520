//! CAT021, ADS-B target reports (EUROCONTROL ASTERIX Part 12, edition 2.6; the UAP is the
//! same for editions 2.1–2.7).
//!
//! One struct per typed item with its LSB and unit; all other items of the UAP are walked by
//! their structure and kept raw ([`Cat021Record::raw_items`]).
//!
//! ```
//! use survfuse_asterix::cat021::HighResPosition;
//! use survfuse_asterix::item::Item;
//! // latitude 2²⁹ × 180/2³⁰ ° = 90°, longitude −2²⁹ × 180/2³⁰ ° = −90°
//! let p = HighResPosition::decode(&[0x20, 0, 0, 0, 0xE0, 0, 0, 0]).unwrap();
//! assert_eq!((p.latitude_deg, p.longitude_deg), (90.0, -90.0));
//! ```

use serde::Serialize;

use super::cat048::{FL_LSB_M, SPEED_LSB_MPS};
use super::error::EncodeError;
use super::framing::{Format, ItemDef, Uap};
use super::item::{
    AircraftAddress, Callsign, DataSourceId, Extents, FT_M, Further, Item, KT_MPS, Mode3ACode,
    TURN_RAD, TimeOfDay, TrackNumber, asterix_record, be, field, fixed, put_be, q_angle, q_signed,
    q_unsigned, signed,
};

const fn d(name: &'static str, format: Format) -> Option<ItemDef> {
    Some(ItemDef { name, format })
}

static I220_SUBS: [Option<Format>; 4] = [
    Some(Format::Fixed(2)),
    Some(Format::Fixed(2)),
    Some(Format::Fixed(2)),
    Some(Format::Fixed(1)),
];
static I110_SUBS: [Option<Format>; 2] = [Some(Format::Extended), Some(Format::Repetitive(15))];
static I295_SUBS: [Option<Format>; 23] = [Some(Format::Fixed(1)); 23];

/// The CAT021 UAP (editions 2.1–2.7), FRN 1–49.
pub static UAP: [Option<ItemDef>; 49] = [
    d("I021/010", Format::Fixed(2)),
    d("I021/040", Format::Extended),
    d("I021/161", Format::Fixed(2)),
    d("I021/015", Format::Fixed(1)),
    d("I021/071", Format::Fixed(3)),
    d("I021/130", Format::Fixed(6)),
    d("I021/131", Format::Fixed(8)),
    d("I021/072", Format::Fixed(3)),
    d("I021/150", Format::Fixed(2)),
    d("I021/151", Format::Fixed(2)),
    d("I021/080", Format::Fixed(3)),
    d("I021/073", Format::Fixed(3)),
    d("I021/074", Format::Fixed(4)),
    d("I021/075", Format::Fixed(3)),
    d("I021/076", Format::Fixed(4)),
    d("I021/140", Format::Fixed(2)),
    d("I021/090", Format::Extended),
    d("I021/210", Format::Fixed(1)),
    d("I021/070", Format::Fixed(2)),
    d("I021/230", Format::Fixed(2)),
    d("I021/145", Format::Fixed(2)),
    d("I021/152", Format::Fixed(2)),
    d("I021/200", Format::Fixed(1)),
    d("I021/155", Format::Fixed(2)),
    d("I021/157", Format::Fixed(2)),
    d("I021/160", Format::Fixed(4)),
    d("I021/165", Format::Fixed(2)),
    d("I021/077", Format::Fixed(3)),
    d("I021/170", Format::Fixed(6)),
    d("I021/020", Format::Fixed(1)),
    d("I021/220", Format::Compound(&I220_SUBS)),
    d("I021/146", Format::Fixed(2)),
    d("I021/148", Format::Fixed(2)),
    d("I021/110", Format::Compound(&I110_SUBS)),
    d("I021/016", Format::Fixed(1)),
    d("I021/008", Format::Fixed(1)),
    d("I021/271", Format::Extended),
    d("I021/132", Format::Fixed(1)),
    d("I021/250", Format::Repetitive(8)),
    d("I021/260", Format::Fixed(7)),
    d("I021/400", Format::Fixed(1)),
    d("I021/295", Format::Compound(&I295_SUBS)),
    None,
    None,
    None,
    None,
    None,
    d("I021/RE", Format::Explicit),
    d("I021/SP", Format::Explicit),
];

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}

asterix_record! {
    /// A CAT021 record.
    pub struct Cat021Record: category 21, uap UAP {
        1 "I010" /// Data source identifier (the ground station).
        i010: DataSourceId,
        2 "I040" /// Target report descriptor.
        i040: TargetReportDescriptor,
        3 "I161" /// Track number.
        i161: TrackNumber,
        4 "I015" /// Service identification.
        i015: ServiceId,
        5 "I071" /// Time of applicability for position.
        i071: TimeOfDay,
        6 "I130" /// Position in WGS-84 (LSB 180/2²³ °).
        i130: Position,
        7 "I131" /// High-resolution position in WGS-84 (LSB 180/2³⁰ °).
        i131: HighResPosition,
        8 "I072" /// Time of applicability for velocity.
        i072: TimeOfDay,
        9 "I150" /// Air speed (IAS or Mach).
        i150: AirSpeed,
        10 "I151" /// True airspeed.
        i151: TrueAirspeed,
        11 "I080" /// Target (ICAO 24-bit) address.
        i080: AircraftAddress,
        12 "I073" /// Time of message reception for position.
        i073: TimeOfDay,
        13 "I074" /// Time of message reception of position, high precision.
        i074: HighPrecisionTime,
        14 "I075" /// Time of message reception for velocity.
        i075: TimeOfDay,
        15 "I076" /// Time of message reception of velocity, high precision.
        i076: HighPrecisionTime,
        16 "I140" /// Geometric height.
        i140: GeometricHeight,
        17 "I090" /// Quality indicators (NUCr/NACv, NUCp/NIC, NICbaro, SIL, NACp, SILS, SDA, GVA, PIC).
        i090: QualityIndicators,
        18 "I210" /// MOPS version.
        i210: MopsVersion,
        19 "I070" /// Mode 3/A code.
        i070: Mode3A,
        21 "I145" /// Flight level.
        i145: FlightLevel,
        23 "I200" /// Target status.
        i200: TargetStatus,
        24 "I155" /// Barometric vertical rate.
        i155: VerticalRate,
        25 "I157" /// Geometric vertical rate.
        i157: VerticalRate,
        26 "I160" /// Airborne ground vector.
        i160: GroundVector,
        28 "I077" /// Time of ASTERIX report transmission.
        i077: TimeOfDay,
        29 "I170" /// Target identification.
        i170: Callsign,
        35 "I016" /// Service management (report period).
        i016: ServiceManagement,
        36 "I008" /// Aircraft operational status.
        i008: OperationalStatus,
    }
}

/// I021/040 target report descriptor (extended; 5 extents typed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct TargetReportDescriptor {
    /// Number of octets received.
    pub extents: u8,
    /// ATP: address type (0 24-bit ICAO, 1 duplicate, 2 surface vehicle, 3 anonymous).
    pub atp: u8,
    /// ARC: altitude reporting capability (0 25 ft, 1 100 ft, 2 unknown).
    pub arc: u8,
    /// RC: range check.
    pub rc: u8,
    /// RAB: 1 report from a field monitor.
    pub rab: u8,
    /// DCR: differential correction.
    pub dcr: u8,
    /// GBS: ground bit set.
    pub gbs: u8,
    /// SIM: simulated target.
    pub sim: u8,
    /// TST: test target.
    pub tst: u8,
    /// SAA: selected altitude available.
    pub saa: u8,
    /// CL: confidence level.
    pub cl: u8,
    /// LLC: list lookup check.
    pub llc: u8,
    /// IPC: independent position check failed.
    pub ipc: u8,
    /// NOGO: no-go bit.
    pub nogo: u8,
    /// CPR: compact position reporting validation failed.
    pub cpr: u8,
    /// LDPJ: local decoding position jump.
    pub ldpj: u8,
    /// RCF: range check failed.
    pub rcf: u8,
    /// TBC: total bits corrected, `EP<<6 | VAL`.
    pub tbc: u8,
    /// MBC: maximum bits corrected, `EP<<6 | VAL`.
    pub mbc: u8,
    /// Spare bit of the second extension as received.
    #[serde(skip)]
    pub spare: u8,
    /// Further extents, raw.
    #[serde(skip_serializing_if = "Further::is_empty")]
    pub further: Further,
}

impl Item for TargetReportDescriptor {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let e = Extents::read(bytes)?;
        let (a, b, c) = (e.get(0), e.get(1), e.get(2));
        Ok(TargetReportDescriptor {
            extents: e.len as u8,
            atp: field(a, 5, 3) as u8,
            arc: field(a, 3, 2) as u8,
            rc: field(a, 2, 1) as u8,
            rab: field(a, 1, 1) as u8,
            dcr: field(b, 7, 1) as u8,
            gbs: field(b, 6, 1) as u8,
            sim: field(b, 5, 1) as u8,
            tst: field(b, 4, 1) as u8,
            saa: field(b, 3, 1) as u8,
            cl: field(b, 1, 2) as u8,
            spare: field(c, 7, 1) as u8,
            llc: field(c, 6, 1) as u8,
            ipc: field(c, 5, 1) as u8,
            nogo: field(c, 4, 1) as u8,
            cpr: field(c, 3, 1) as u8,
            ldpj: field(c, 2, 1) as u8,
            rcf: field(c, 1, 1) as u8,
            tbc: field(e.get(3), 1, 7) as u8,
            mbc: field(e.get(4), 1, 7) as u8,
            further: Further::of(&e, 5),
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let mut o = vec![
            (self.atp & 7) << 5 | (self.arc & 3) << 3 | (self.rc & 1) << 2 | (self.rab & 1) << 1,
            (self.dcr & 1) << 7
                | (self.gbs & 1) << 6
                | (self.sim & 1) << 5
                | (self.tst & 1) << 4
                | (self.saa & 1) << 3
                | (self.cl & 3) << 1,
            (self.spare & 1) << 7
                | (self.llc & 1) << 6
                | (self.ipc & 1) << 5
                | (self.nogo & 1) << 4
                | (self.cpr & 1) << 3
                | (self.ldpj & 1) << 2
                | (self.rcf & 1) << 1,
            (self.tbc & 0x7F) << 1,
            (self.mbc & 0x7F) << 1,
        ];
        o.extend_from_slice(self.further.as_slice());
        Extents::write(&o, self.extents as usize, out);
        Ok(())
    }
}

/// I021/015 service identification.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct ServiceId {
    /// Service identifier, as assigned by the ground station.
    pub service_id: u8,
}

impl Item for ServiceId {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let [service_id] = fixed::<1>(bytes)?;
        Ok(ServiceId { service_id })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.push(self.service_id);
        Ok(())
    }
}

/// LSB of I021/130 latitude and longitude: 180/2²³ °.
pub const POSITION_LSB_DEG: f64 = 180.0 / 8_388_608.0;
/// LSB of I021/131 latitude and longitude: 180/2³⁰ °.
pub const HIGH_RES_POSITION_LSB_DEG: f64 = 180.0 / 1_073_741_824.0;

/// I021/130 position in WGS-84, 24-bit two's complement, LSB 180/2²³ ° (≈ 2.4 m).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Position {
    /// Latitude, degrees north.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
}

impl Item for Position {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<6>(bytes)?);
        Ok(Position {
            latitude_deg: signed(field(v, 24, 24), 24) as f64 * POSITION_LSB_DEG,
            longitude_deg: signed(field(v, 0, 24), 24) as f64 * POSITION_LSB_DEG,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let lat = q_signed(
            "I021/130",
            "latitude_deg",
            self.latitude_deg,
            POSITION_LSB_DEG,
            24,
        )?;
        let lon = q_signed(
            "I021/130",
            "longitude_deg",
            self.longitude_deg,
            POSITION_LSB_DEG,
            24,
        )?;
        put_be(out, lat << 24 | lon, 6);
        Ok(())
    }
}

/// I021/131 high-resolution position, 32-bit two's complement, LSB 180/2³⁰ ° (≈ 1.9 cm).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct HighResPosition {
    /// Latitude, degrees north.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
}

impl Item for HighResPosition {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<8>(bytes)?);
        Ok(HighResPosition {
            latitude_deg: signed(field(v, 32, 32), 32) as f64 * HIGH_RES_POSITION_LSB_DEG,
            longitude_deg: signed(field(v, 0, 32), 32) as f64 * HIGH_RES_POSITION_LSB_DEG,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        const N: &str = "I021/131";
        let lat = q_signed(
            N,
            "latitude_deg",
            self.latitude_deg,
            HIGH_RES_POSITION_LSB_DEG,
            32,
        )?;
        let lon = q_signed(
            N,
            "longitude_deg",
            self.longitude_deg,
            HIGH_RES_POSITION_LSB_DEG,
            32,
        )?;
        put_be(out, lat << 32 | lon, 8);
        Ok(())
    }
}

/// I021/150 air speed: IAS (LSB 2⁻¹⁴ NM/s) when `im` is 0, Mach (LSB 0.001) when 1.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct AirSpeed {
    /// IM: 0 IAS, 1 Mach.
    pub im: u8,
    /// Indicated airspeed (when `im` = 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ias_mps: Option<f64>,
    /// Mach number (when `im` = 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mach: Option<f64>,
}

impl Item for AirSpeed {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<2>(bytes)?);
        let im = field(v, 15, 1) as u8;
        let raw = field(v, 0, 15) as f64;
        Ok(if im == 0 {
            AirSpeed {
                im,
                ias_mps: Some(raw * SPEED_LSB_MPS),
                mach: None,
            }
        } else {
            AirSpeed {
                im,
                ias_mps: None,
                mach: Some(raw * 0.001),
            }
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let raw = match (self.im, self.ias_mps, self.mach) {
            (0, Some(ias), _) => q_unsigned("I021/150", "ias_mps", ias, SPEED_LSB_MPS, 15)?,
            (1, _, Some(m)) => q_unsigned("I021/150", "mach", m, 0.001, 15)? | 0x8000,
            _ => {
                return Err(EncodeError::BadRawItem {
                    item: "I021/150",
                    reason: "IM disagrees with the value given",
                });
            }
        };
        put_be(out, raw, 2);
        Ok(())
    }
}

/// I021/151 true airspeed, LSB 1 kt.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct TrueAirspeed {
    /// RE: 1 the value exceeds the range (the field then holds the maximum).
    pub re: u8,
    /// True airspeed.
    pub tas_mps: f64,
}

impl Item for TrueAirspeed {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<2>(bytes)?);
        Ok(TrueAirspeed {
            re: field(v, 15, 1) as u8,
            tas_mps: field(v, 0, 15) as f64 * KT_MPS,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let tas = q_unsigned("I021/151", "tas_mps", self.tas_mps, KT_MPS, 15)?;
        put_be(out, u64::from(self.re & 1) << 15 | tas, 2);
        Ok(())
    }
}

/// LSB of I021/074 and I021/076 fractions: 2⁻³⁰ s.
pub const HIGH_PRECISION_LSB_S: f64 = 1.0 / 1_073_741_824.0;

/// I021/074, I021/076 high-precision time of message reception: the fraction of the second
/// and how the full second relates to the 3-octet time item (FSI).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct HighPrecisionTime {
    /// FSI: 3 same whole second as the time item, 2 minus one, 1 plus one, 0 reserved.
    pub fsi: u8,
    /// Fractional part of the second, LSB 2⁻³⁰ s.
    pub fraction_s: f64,
}

impl Item for HighPrecisionTime {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<4>(bytes)?);
        Ok(HighPrecisionTime {
            fsi: field(v, 30, 2) as u8,
            fraction_s: field(v, 0, 30) as f64 * HIGH_PRECISION_LSB_S,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let frac = q_unsigned(
            "I021/074",
            "fraction_s",
            self.fraction_s,
            HIGH_PRECISION_LSB_S,
            30,
        )?;
        put_be(out, u64::from(self.fsi & 3) << 30 | frac, 4);
        Ok(())
    }
}

/// LSB of I021/140: 6.25 ft.
pub const GEOMETRIC_HEIGHT_LSB_M: f64 = 6.25 * FT_M;

/// I021/140 geometric height above the WGS-84 ellipsoid, LSB 6.25 ft.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct GeometricHeight {
    /// Height.
    pub height_m: f64,
}

impl Item for GeometricHeight {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<2>(bytes)?);
        Ok(GeometricHeight {
            height_m: signed(v, 16) as f64 * GEOMETRIC_HEIGHT_LSB_M,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        put_be(
            out,
            q_signed(
                "I021/140",
                "height_m",
                self.height_m,
                GEOMETRIC_HEIGHT_LSB_M,
                16,
            )?,
            2,
        );
        Ok(())
    }
}

/// I021/090 quality indicators (extended; 4 extents typed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct QualityIndicators {
    /// Number of octets received.
    pub extents: u8,
    /// NUCr or NACv (velocity).
    pub nucr_nacv: u8,
    /// NUCp or NIC (position integrity).
    pub nucp_nic: u8,
    /// NICbaro (extent 1).
    pub nic_baro: u8,
    /// SIL.
    pub sil: u8,
    /// NACp (position accuracy).
    pub nacp: u8,
    /// SILS: SIL supplement (extent 2).
    pub sils: u8,
    /// SDA: system design assurance.
    pub sda: u8,
    /// GVA: geometric altitude accuracy.
    pub gva: u8,
    /// PIC: position integrity category (extent 3).
    pub pic: u8,
    /// The 3 low bits after PIC (spare in 2.6; SRC and spare in 2.7), as received.
    #[serde(skip_serializing_if = "super::item::is_zero_u8")]
    pub pic_low_bits: u8,
    /// Spare bits of extent 2 as received.
    #[serde(skip)]
    pub spare: u8,
    /// Further extents (2.7 validation items), raw.
    #[serde(skip_serializing_if = "Further::is_empty")]
    pub further: Further,
}

impl Item for QualityIndicators {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let e = Extents::read(bytes)?;
        let (a, b, c, p) = (e.get(0), e.get(1), e.get(2), e.get(3));
        Ok(QualityIndicators {
            extents: e.len as u8,
            nucr_nacv: field(a, 5, 3) as u8,
            nucp_nic: field(a, 1, 4) as u8,
            nic_baro: field(b, 7, 1) as u8,
            sil: field(b, 5, 2) as u8,
            nacp: field(b, 1, 4) as u8,
            spare: field(c, 6, 2) as u8,
            sils: field(c, 5, 1) as u8,
            sda: field(c, 3, 2) as u8,
            gva: field(c, 1, 2) as u8,
            pic: field(p, 4, 4) as u8,
            pic_low_bits: field(p, 1, 3) as u8,
            further: Further::of(&e, 4),
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let mut o = vec![
            (self.nucr_nacv & 7) << 5 | (self.nucp_nic & 0xF) << 1,
            (self.nic_baro & 1) << 7 | (self.sil & 3) << 5 | (self.nacp & 0xF) << 1,
            (self.spare & 3) << 6
                | (self.sils & 1) << 5
                | (self.sda & 3) << 3
                | (self.gva & 3) << 1,
            (self.pic & 0xF) << 4 | (self.pic_low_bits & 7) << 1,
        ];
        o.extend_from_slice(self.further.as_slice());
        Extents::write(&o, self.extents as usize, out);
        Ok(())
    }
}

/// I021/210 MOPS version.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct MopsVersion {
    /// VNS: 1 version not supported.
    pub vns: u8,
    /// VN: 0 ED102/DO-260, 1 DO-260A, 2 ED102A/DO-260B, 3 ED-102B/DO-260C.
    pub vn: u8,
    /// LTT: link technology (0 other, 1 UAT, 2 1090 ES, 3 VDL 4).
    pub ltt: u8,
}

impl Item for MopsVersion {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = u64::from(fixed::<1>(bytes)?[0]);
        Ok(MopsVersion {
            vns: field(v, 6, 1) as u8,
            vn: field(v, 3, 3) as u8,
            ltt: field(v, 0, 3) as u8,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.push((self.vns & 1) << 6 | (self.vn & 7) << 3 | (self.ltt & 7));
        Ok(())
    }
}

/// I021/070 Mode 3/A code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Mode3A {
    /// The code, four octal digits.
    pub mode_3a: Mode3ACode,
}

impl Item for Mode3A {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<2>(bytes)?);
        Ok(Mode3A {
            mode_3a: Mode3ACode(field(v, 0, 12) as u16),
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        put_be(out, u64::from(self.mode_3a.0 & 0xFFF), 2);
        Ok(())
    }
}

/// I021/145 flight level, signed, LSB 1/4 FL.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct FlightLevel {
    /// Pressure altitude (flight level × 100 ft in metres).
    pub pressure_altitude_m: f64,
}

impl FlightLevel {
    /// The flight level in hundreds of feet.
    pub fn flight_level(&self) -> f64 {
        self.pressure_altitude_m / super::item::FL_M
    }
}

impl Item for FlightLevel {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<2>(bytes)?);
        Ok(FlightLevel {
            pressure_altitude_m: signed(v, 16) as f64 * FL_LSB_M,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let fl = q_signed(
            "I021/145",
            "pressure_altitude_m",
            self.pressure_altitude_m,
            FL_LSB_M,
            16,
        )?;
        put_be(out, fl, 2);
        Ok(())
    }
}

/// I021/200 target status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct TargetStatus {
    /// ICF: intent change flag.
    pub icf: u8,
    /// LNAV: 1 LNAV mode not engaged.
    pub lnav: u8,
    /// ME: military emergency.
    pub me: u8,
    /// PS: priority status (0 none, 1 general emergency, …).
    pub ps: u8,
    /// SS: surveillance status (0 none, 1 permanent alert, 2 temporary alert, 3 SPI).
    pub ss: u8,
}

impl Item for TargetStatus {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = u64::from(fixed::<1>(bytes)?[0]);
        Ok(TargetStatus {
            icf: field(v, 7, 1) as u8,
            lnav: field(v, 6, 1) as u8,
            me: field(v, 5, 1) as u8,
            ps: field(v, 2, 3) as u8,
            ss: field(v, 0, 2) as u8,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.push(
            (self.icf & 1) << 7
                | (self.lnav & 1) << 6
                | (self.me & 1) << 5
                | (self.ps & 7) << 2
                | (self.ss & 3),
        );
        Ok(())
    }
}

/// LSB of I021/155 and I021/157: 6.25 ft/min.
pub const VERTICAL_RATE_LSB_MPS: f64 = 6.25 * FT_M / 60.0;

/// I021/155 barometric or I021/157 geometric vertical rate, signed 15 bits, LSB 6.25 ft/min.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct VerticalRate {
    /// RE: 1 value exceeds the range.
    pub re: u8,
    /// Vertical rate, positive up.
    pub vertical_rate_mps: f64,
}

impl Item for VerticalRate {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<2>(bytes)?);
        Ok(VerticalRate {
            re: field(v, 15, 1) as u8,
            vertical_rate_mps: signed(field(v, 0, 15), 15) as f64 * VERTICAL_RATE_LSB_MPS,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let r = q_signed(
            "I021/155",
            "vertical_rate_mps",
            self.vertical_rate_mps,
            VERTICAL_RATE_LSB_MPS,
            15,
        )?;
        put_be(out, u64::from(self.re & 1) << 15 | r, 2);
        Ok(())
    }
}

/// I021/160 airborne ground vector.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct GroundVector {
    /// RE: 1 value exceeds the range.
    pub re: u8,
    /// Ground speed, LSB 2⁻¹⁴ NM/s, 15 bits.
    pub ground_speed_mps: f64,
    /// Track angle from true north, clockwise, LSB 360°/2¹⁶.
    pub track_angle_rad: f64,
}

impl Item for GroundVector {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<4>(bytes)?);
        Ok(GroundVector {
            re: field(v, 31, 1) as u8,
            ground_speed_mps: field(v, 16, 15) as f64 * SPEED_LSB_MPS,
            track_angle_rad: field(v, 0, 16) as f64 * TURN_RAD / 65536.0,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let gs = q_unsigned(
            "I021/160",
            "ground_speed_mps",
            self.ground_speed_mps,
            SPEED_LSB_MPS,
            15,
        )?;
        let ta = q_angle(
            "I021/160",
            "track_angle_rad",
            self.track_angle_rad,
            TURN_RAD / 65536.0,
            16,
        )?;
        put_be(out, u64::from(self.re & 1) << 31 | gs << 16 | ta, 4);
        Ok(())
    }
}

/// I021/016 service management: report period, LSB 0.5 s.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ServiceManagement {
    /// Report period.
    pub report_period_s: f64,
}

impl Item for ServiceManagement {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        Ok(ServiceManagement {
            report_period_s: f64::from(fixed::<1>(bytes)?[0]) * 0.5,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.push(q_unsigned("I021/016", "report_period_s", self.report_period_s, 0.5, 8)? as u8);
        Ok(())
    }
}

/// I021/008 aircraft operational status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct OperationalStatus {
    /// RA: TCAS resolution advisory active.
    pub ra: u8,
    /// TC: target trajectory change report capability.
    pub tc: u8,
    /// TS: target state report capability.
    pub ts: u8,
    /// ARV: air-referenced velocity report capability.
    pub arv: u8,
    /// CDTI/A: cockpit display of traffic information, airborne.
    pub cdtia: u8,
    /// Not TCAS: 1 TCAS not operational.
    pub not_tcas: u8,
    /// SA: single antenna.
    pub sa: u8,
}

impl Item for OperationalStatus {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = u64::from(fixed::<1>(bytes)?[0]);
        Ok(OperationalStatus {
            ra: field(v, 7, 1) as u8,
            tc: field(v, 5, 2) as u8,
            ts: field(v, 4, 1) as u8,
            arv: field(v, 3, 1) as u8,
            cdtia: field(v, 2, 1) as u8,
            not_tcas: field(v, 1, 1) as u8,
            sa: field(v, 0, 1) as u8,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.push(
            (self.ra & 1) << 7
                | (self.tc & 3) << 5
                | (self.ts & 1) << 4
                | (self.arv & 1) << 3
                | (self.cdtia & 1) << 2
                | (self.not_tcas & 1) << 1
                | (self.sa & 1),
        );
        Ok(())
    }
}
