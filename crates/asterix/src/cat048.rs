//! CAT048, monoradar target reports (EUROCONTROL ASTERIX Part 4, edition 1.31; the UAP is
//! the same for editions 1.27–1.32).
//!
//! One struct per typed item, each documenting its LSB and unit; every other item of the UAP
//! is walked by its structure and kept raw ([`Cat048Record::raw_items`]).
//!
//! ```
//! use survfuse_asterix::{decode_datagram, Record};
//! // the CAT048 sample of CroatiaControl's asterix project (one record)
//! let block = [
//!     0x30, 0x00, 0x30, 0xFD, 0xF7, 0x02, 0x19, 0xC9, 0x35, 0x6D, 0x4D, 0xA0, 0xC5, 0xAF,
//!     0xF1, 0xE0, 0x02, 0x00, 0x05, 0x28, 0x3C, 0x66, 0x0C, 0x10, 0xC2, 0x36, 0xD4, 0x18,
//!     0x20, 0x01, 0xC0, 0x78, 0x00, 0x31, 0xBC, 0x00, 0x00, 0x40, 0x0D, 0xEB, 0x07, 0xB9,
//!     0x58, 0x2E, 0x41, 0x00, 0x20, 0xF5,
//! ];
//! let mut records = Vec::new();
//! decode_datagram(&block, |r| records.push(r.record.clone()), |e| panic!("{e}"));
//! let Record::Cat048(r) = &records[0] else { panic!() };
//! let polar = r.i040.unwrap();
//! assert!((polar.rho_m / 1852.0 - 197.68359375).abs() < 1e-9);
//! assert_eq!(r.i220.unwrap().to_string(), "3C660C");
//! ```

use serde::Serialize;

use super::error::EncodeError;
use super::framing::{Format, ItemDef, Uap};
use super::item::{
    AircraftAddress, Callsign, DataSourceId, Extents, FL_M, FT_M, Further, Item, Mode3ACode, NM_M,
    TURN_RAD, TimeOfDay, TrackNumber, asterix_record, be, field, fixed, put_be, q_angle, q_signed,
    q_unsigned, signed,
};

const fn d(name: &'static str, format: Format) -> Option<ItemDef> {
    Some(ItemDef { name, format })
}

static I130_SUBS: [Option<Format>; 7] = [Some(Format::Fixed(1)); 7];
static I120_SUBS: [Option<Format>; 2] = [Some(Format::Fixed(2)), Some(Format::Repetitive(6))];

/// The CAT048 UAP, FRN 1–28.
pub static UAP: [Option<ItemDef>; 28] = [
    d("I048/010", Format::Fixed(2)),
    d("I048/140", Format::Fixed(3)),
    d("I048/020", Format::Extended),
    d("I048/040", Format::Fixed(4)),
    d("I048/070", Format::Fixed(2)),
    d("I048/090", Format::Fixed(2)),
    d("I048/130", Format::Compound(&I130_SUBS)),
    d("I048/220", Format::Fixed(3)),
    d("I048/240", Format::Fixed(6)),
    d("I048/250", Format::Repetitive(8)),
    d("I048/161", Format::Fixed(2)),
    d("I048/042", Format::Fixed(4)),
    d("I048/200", Format::Fixed(4)),
    d("I048/170", Format::Extended),
    d("I048/210", Format::Fixed(4)),
    d("I048/030", Format::RepetitiveFx),
    d("I048/080", Format::Fixed(2)),
    d("I048/100", Format::Fixed(4)),
    d("I048/110", Format::Fixed(2)),
    d("I048/120", Format::Compound(&I120_SUBS)),
    d("I048/230", Format::Fixed(2)),
    d("I048/260", Format::Fixed(7)),
    d("I048/055", Format::Fixed(1)),
    d("I048/050", Format::Fixed(2)),
    d("I048/065", Format::Fixed(1)),
    d("I048/060", Format::Fixed(2)),
    d("I048/SP", Format::Explicit),
    d("I048/RE", Format::Explicit),
];

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}

asterix_record! {
    /// A CAT048 record.
    pub struct Cat048Record: category 48, uap UAP {
        1 "I010" /// Data source identifier.
        i010: DataSourceId,
        2 "I140" /// Time of day (detection time, UTC).
        i140: TimeOfDay,
        3 "I020" /// Target report descriptor.
        i020: TargetReportDescriptor,
        4 "I040" /// Measured position in polar coordinates (slant range, azimuth).
        i040: MeasuredPolar,
        5 "I070" /// Mode 3/A code.
        i070: Mode3A,
        6 "I090" /// Flight level (Mode C), signed.
        i090: FlightLevel,
        7 "I130" /// Radar plot characteristics.
        i130: PlotCharacteristics,
        8 "I220" /// Mode S aircraft address.
        i220: AircraftAddress,
        9 "I240" /// Aircraft identification.
        i240: Callsign,
        10 "I250" /// Mode S MB data (BDS registers, raw).
        i250: BdsRegisters,
        11 "I161" /// Track number.
        i161: TrackNumber,
        12 "I042" /// Calculated position in Cartesian coordinates.
        i042: CartesianPosition,
        13 "I200" /// Calculated track velocity in polar coordinates.
        i200: TrackVelocity,
        14 "I170" /// Track status.
        i170: TrackStatus,
        15 "I210" /// Track quality.
        i210: TrackQuality,
        19 "I110" /// Height measured by a 3D radar.
        i110: Height3d,
        21 "I230" /// Communications/ACAS capability and flight status.
        i230: CommsAcas,
    }
}

/// I048/020 target report descriptor (extended; up to 3 extents are typed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct TargetReportDescriptor {
    /// Number of octets received (an encoder writes at least this many).
    pub extents: u8,
    /// TYP: 0 no detection, 1 PSR, 2 SSR, 3 SSR+PSR, 4 Mode S all-call, 5 Mode S roll-call,
    /// 6 all-call+PSR, 7 roll-call+PSR.
    pub typ: u8,
    /// SIM: 1 simulated.
    pub sim: u8,
    /// RDP: RDP chain 1 (0) or 2 (1).
    pub rdp: u8,
    /// SPI: special position identification.
    pub spi: u8,
    /// RAB: 1 report from a field monitor.
    pub rab: u8,
    /// TST: 1 test target (extent 1).
    pub tst: u8,
    /// ERR: 1 extended range present.
    pub err: u8,
    /// XPP: 1 X-pulse present.
    pub xpp: u8,
    /// ME: military emergency.
    pub me: u8,
    /// MI: military identification.
    pub mi: u8,
    /// FOE/FRI: Mode 4 result.
    pub foe_fri: u8,
    /// ADSB EP and VAL bits (extent 2), as `EP<<1 | VAL`.
    pub adsb: u8,
    /// SCN EP and VAL bits.
    pub scn: u8,
    /// PAI EP and VAL bits.
    pub pai: u8,
    /// Further extents not defined by edition 1.31, kept raw (FX cleared).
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
            typ: field(a, 5, 3) as u8,
            sim: field(a, 4, 1) as u8,
            rdp: field(a, 3, 1) as u8,
            spi: field(a, 2, 1) as u8,
            rab: field(a, 1, 1) as u8,
            tst: field(b, 7, 1) as u8,
            err: field(b, 6, 1) as u8,
            xpp: field(b, 5, 1) as u8,
            me: field(b, 4, 1) as u8,
            mi: field(b, 3, 1) as u8,
            foe_fri: field(b, 1, 2) as u8,
            adsb: field(c, 6, 2) as u8,
            scn: field(c, 4, 2) as u8,
            pai: field(c, 2, 2) as u8,
            further: Further::of(&e, 3),
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let mut o = vec![
            (self.typ & 7) << 5
                | (self.sim & 1) << 4
                | (self.rdp & 1) << 3
                | (self.spi & 1) << 2
                | (self.rab & 1) << 1,
            (self.tst & 1) << 7
                | (self.err & 1) << 6
                | (self.xpp & 1) << 5
                | (self.me & 1) << 4
                | (self.mi & 1) << 3
                | (self.foe_fri & 3) << 1,
            (self.adsb & 3) << 6 | (self.scn & 3) << 4 | (self.pai & 3) << 2,
        ];
        o.extend_from_slice(self.further.as_slice());
        Extents::write(&o, self.extents as usize, out);
        Ok(())
    }
}

/// LSB of I048/040 RHO: 1/256 NM.
pub const RHO_LSB_M: f64 = NM_M / 256.0;
/// LSB of I048/040 THETA: 360°/2¹⁶.
pub const THETA_LSB_RAD: f64 = TURN_RAD / 65536.0;

/// I048/040 measured position: slant range and azimuth from the radar.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct MeasuredPolar {
    /// Slant range, LSB 1/256 NM (7.234 m), below 256 NM.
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
        let rho = q_unsigned("I048/040", "rho_m", self.rho_m, RHO_LSB_M, 16)?;
        let theta = q_angle("I048/040", "theta_rad", self.theta_rad, THETA_LSB_RAD, 16)?;
        put_be(out, rho << 16 | theta, 4);
        Ok(())
    }
}

/// I048/070 Mode 3/A code with its validity bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Mode3A {
    /// V: 1 code not validated.
    pub v: u8,
    /// G: 1 garbled.
    pub g: u8,
    /// L: 1 code not extracted during the last scan (smoothed).
    pub l: u8,
    /// The code, four octal digits.
    pub mode_3a: Mode3ACode,
}

impl Item for Mode3A {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<2>(bytes)?);
        Ok(Mode3A {
            v: field(v, 15, 1) as u8,
            g: field(v, 14, 1) as u8,
            l: field(v, 13, 1) as u8,
            mode_3a: Mode3ACode(field(v, 0, 12) as u16),
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let v = u64::from(self.v & 1) << 15
            | u64::from(self.g & 1) << 14
            | u64::from(self.l & 1) << 13
            | u64::from(self.mode_3a.0 & 0xFFF);
        put_be(out, v, 2);
        Ok(())
    }
}

/// LSB of a CAT048/CAT021 flight level: 1/4 FL (25 ft).
pub const FL_LSB_M: f64 = FL_M / 4.0;

/// I048/090 flight level (Mode C), read as signed 14 bits (the edition text says unsigned;
/// fielded radars send two's complement, e.g. 0x3FFC for FL −1).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct FlightLevel {
    /// V: 1 code not validated.
    pub v: u8,
    /// G: 1 garbled.
    pub g: u8,
    /// Pressure altitude (flight level × 100 ft in metres), LSB 1/4 FL = 7.62 m.
    pub pressure_altitude_m: f64,
}

impl FlightLevel {
    /// The flight level in hundreds of feet.
    pub fn flight_level(&self) -> f64 {
        self.pressure_altitude_m / FL_M
    }
}

impl Item for FlightLevel {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<2>(bytes)?);
        Ok(FlightLevel {
            v: field(v, 15, 1) as u8,
            g: field(v, 14, 1) as u8,
            pressure_altitude_m: signed(field(v, 0, 14), 14) as f64 * FL_LSB_M,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let fl = q_signed(
            "I048/090",
            "pressure_altitude_m",
            self.pressure_altitude_m,
            FL_LSB_M,
            14,
        )?;
        put_be(
            out,
            u64::from(self.v & 1) << 15 | u64::from(self.g & 1) << 14 | fl,
            2,
        );
        Ok(())
    }
}

/// LSB of I048/130 SRL and PRL: 360°/2¹³.
pub const RUNLENGTH_LSB_RAD: f64 = TURN_RAD / 8192.0;

/// I048/130 radar plot characteristics (compound; every subfield optional).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PlotCharacteristics {
    /// SRL: SSR plot runlength, LSB 360°/2¹³.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub srl_rad: Option<f64>,
    /// SRR: number of received SSR replies.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub srr: Option<u8>,
    /// SAM: amplitude of the SSR reply, dBm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sam_dbm: Option<i8>,
    /// PRL: primary plot runlength, LSB 360°/2¹³.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prl_rad: Option<f64>,
    /// PAM: amplitude of the primary plot, dBm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pam_dbm: Option<i8>,
    /// RPD: range difference PSR − SSR, LSB 1/256 NM.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rpd_m: Option<f64>,
    /// APD: azimuth difference PSR − SSR, LSB 360°/2¹⁴.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub apd_rad: Option<f64>,
}

impl Item for PlotCharacteristics {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let (&primary, rest) = bytes.split_first().ok_or("empty compound item")?;
        if primary & 1 != 0 {
            return Err("I048/130 primary subfield extends beyond 7 subfields");
        }
        let mut out = PlotCharacteristics::default();
        let mut data = rest.iter();
        let mut next = || data.next().copied().ok_or("subfield missing");
        if primary & 0x80 != 0 {
            out.srl_rad = Some(f64::from(next()?) * RUNLENGTH_LSB_RAD);
        }
        if primary & 0x40 != 0 {
            out.srr = Some(next()?);
        }
        if primary & 0x20 != 0 {
            out.sam_dbm = Some(next()? as i8);
        }
        if primary & 0x10 != 0 {
            out.prl_rad = Some(f64::from(next()?) * RUNLENGTH_LSB_RAD);
        }
        if primary & 0x08 != 0 {
            out.pam_dbm = Some(next()? as i8);
        }
        if primary & 0x04 != 0 {
            out.rpd_m = Some(f64::from(next()? as i8) * RHO_LSB_M);
        }
        if primary & 0x02 != 0 {
            out.apd_rad = Some(f64::from(next()? as i8) * TURN_RAD / 16384.0);
        }
        Ok(out)
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        const N: &str = "I048/130";
        let mut primary = 0u8;
        let mut sub = Vec::with_capacity(7);
        if let Some(v) = self.srl_rad {
            primary |= 0x80;
            sub.push(q_unsigned(N, "srl_rad", v, RUNLENGTH_LSB_RAD, 8)? as u8);
        }
        if let Some(v) = self.srr {
            primary |= 0x40;
            sub.push(v);
        }
        if let Some(v) = self.sam_dbm {
            primary |= 0x20;
            sub.push(v as u8);
        }
        if let Some(v) = self.prl_rad {
            primary |= 0x10;
            sub.push(q_unsigned(N, "prl_rad", v, RUNLENGTH_LSB_RAD, 8)? as u8);
        }
        if let Some(v) = self.pam_dbm {
            primary |= 0x08;
            sub.push(v as u8);
        }
        if let Some(v) = self.rpd_m {
            primary |= 0x04;
            sub.push(q_signed(N, "rpd_m", v, RHO_LSB_M, 8)? as u8);
        }
        if let Some(v) = self.apd_rad {
            primary |= 0x02;
            sub.push(q_signed(N, "apd_rad", v, TURN_RAD / 16384.0, 8)? as u8);
        }
        out.push(primary);
        out.extend_from_slice(&sub);
        Ok(())
    }
}

/// One BDS register of I048/250 (Comm-B data kept raw).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BdsRegister {
    /// The 56-bit MB field.
    pub mb_data: [u8; 7],
    /// BDS1: register number, high nibble.
    pub bds1: u8,
    /// BDS2: register number, low nibble.
    pub bds2: u8,
}

impl Serialize for BdsRegister {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let tt = self.track_and_turn();
        let mut m = s.serialize_map(Some(2 + tt.is_some() as usize))?;
        m.serialize_entry("mb_data_hex", &super::item::hex(&self.mb_data))?;
        m.serialize_entry(
            "bds",
            &format_args!("{:X}{:X}", self.bds1, self.bds2).to_string(),
        )?;
        if let Some(t) = tt {
            m.serialize_entry("track_and_turn", &t)?;
        }
        m.end()
    }
}

impl BdsRegister {
    /// The register decoded, if it is BDS 5,0 (track and turn report).
    pub fn track_and_turn(&self) -> Option<super::bds::TrackAndTurn> {
        ((self.bds1, self.bds2) == (5, 0)).then(|| super::bds::TrackAndTurn::decode(&self.mb_data))
    }

    /// A BDS 5,0 register.
    pub fn from_track_and_turn(t: &super::bds::TrackAndTurn) -> Self {
        BdsRegister {
            mb_data: t.encode(),
            bds1: 5,
            bds2: 0,
        }
    }
}

/// I048/250 Mode S MB data: the BDS registers of the reply.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize)]
#[serde(transparent)]
pub struct BdsRegisters(pub Vec<BdsRegister>);

impl Item for BdsRegisters {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let (&rep, rest) = bytes.split_first().ok_or("empty repetitive item")?;
        if rest.len() != rep as usize * 8 {
            return Err("repetition count disagrees with the item length");
        }
        Ok(BdsRegisters(
            rest.chunks_exact(8)
                .map(|c| BdsRegister {
                    mb_data: [c[0], c[1], c[2], c[3], c[4], c[5], c[6]],
                    bds1: c[7] >> 4,
                    bds2: c[7] & 0xF,
                })
                .collect(),
        ))
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let rep = u8::try_from(self.0.len()).map_err(|_| EncodeError::BadRawItem {
            item: "I048/250",
            reason: "more than 255 registers",
        })?;
        out.push(rep);
        for r in &self.0 {
            out.extend_from_slice(&r.mb_data);
            out.push((r.bds1 & 0xF) << 4 | (r.bds2 & 0xF));
        }
        Ok(())
    }
}

/// LSB of I048/042 X and Y: 1/128 NM.
pub const CART_LSB_M: f64 = NM_M / 128.0;

/// I048/042 calculated position, Cartesian, radar-centred (x east, y north).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct CartesianPosition {
    /// X, LSB 1/128 NM, ±256 NM.
    pub x_m: f64,
    /// Y, LSB 1/128 NM, ±256 NM.
    pub y_m: f64,
}

impl Item for CartesianPosition {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<4>(bytes)?);
        Ok(CartesianPosition {
            x_m: signed(field(v, 16, 16), 16) as f64 * CART_LSB_M,
            y_m: signed(field(v, 0, 16), 16) as f64 * CART_LSB_M,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let x = q_signed("I048/042", "x_m", self.x_m, CART_LSB_M, 16)?;
        let y = q_signed("I048/042", "y_m", self.y_m, CART_LSB_M, 16)?;
        put_be(out, x << 16 | y, 4);
        Ok(())
    }
}

/// LSB of ASTERIX ground speeds: 2⁻¹⁴ NM/s.
pub const SPEED_LSB_MPS: f64 = NM_M / 16384.0;

/// I048/200 calculated track velocity, polar.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct TrackVelocity {
    /// Ground speed, LSB 2⁻¹⁴ NM/s (0.113 m/s).
    pub ground_speed_mps: f64,
    /// Heading from north, clockwise, LSB 360°/2¹⁶.
    pub heading_rad: f64,
}

impl Item for TrackVelocity {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<4>(bytes)?);
        Ok(TrackVelocity {
            ground_speed_mps: field(v, 16, 16) as f64 * SPEED_LSB_MPS,
            heading_rad: field(v, 0, 16) as f64 * THETA_LSB_RAD,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let gs = q_unsigned(
            "I048/200",
            "ground_speed_mps",
            self.ground_speed_mps,
            SPEED_LSB_MPS,
            16,
        )?;
        let hdg = q_angle(
            "I048/200",
            "heading_rad",
            self.heading_rad,
            THETA_LSB_RAD,
            16,
        )?;
        put_be(out, gs << 16 | hdg, 4);
        Ok(())
    }
}

/// I048/170 track status (extended; 2 extents typed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct TrackStatus {
    /// Number of octets received.
    pub extents: u8,
    /// CNF: 0 confirmed, 1 tentative.
    pub cnf: u8,
    /// RAD: 0 combined, 1 PSR, 2 SSR/Mode S, 3 invalid.
    pub rad: u8,
    /// DOU: 1 low confidence in plot-to-track association.
    pub dou: u8,
    /// MAH: 1 horizontal manoeuvre.
    pub mah: u8,
    /// CDM: 0 maintaining, 1 climbing, 2 descending, 3 unknown.
    pub cdm: u8,
    /// TRE: 1 last report of the track.
    pub tre: u8,
    /// GHO: 1 ghost track.
    pub gho: u8,
    /// SUP: 1 track maintained with neighbour information.
    pub sup: u8,
    /// TCC: plot coordinate transformation mechanism.
    pub tcc: u8,
    /// Further extents, raw.
    #[serde(skip_serializing_if = "Further::is_empty")]
    pub further: Further,
}

impl Item for TrackStatus {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let e = Extents::read(bytes)?;
        let (a, b) = (e.get(0), e.get(1));
        Ok(TrackStatus {
            extents: e.len as u8,
            cnf: field(a, 7, 1) as u8,
            rad: field(a, 5, 2) as u8,
            dou: field(a, 4, 1) as u8,
            mah: field(a, 3, 1) as u8,
            cdm: field(a, 1, 2) as u8,
            tre: field(b, 7, 1) as u8,
            gho: field(b, 6, 1) as u8,
            sup: field(b, 5, 1) as u8,
            tcc: field(b, 4, 1) as u8,
            further: Further::of(&e, 2),
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let mut o = vec![
            (self.cnf & 1) << 7
                | (self.rad & 3) << 5
                | (self.dou & 1) << 4
                | (self.mah & 1) << 3
                | (self.cdm & 3) << 1,
            (self.tre & 1) << 7 | (self.gho & 1) << 6 | (self.sup & 1) << 5 | (self.tcc & 1) << 4,
        ];
        o.extend_from_slice(self.further.as_slice());
        Extents::write(&o, self.extents as usize, out);
        Ok(())
    }
}

/// I048/210 track quality (standard deviations).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct TrackQuality {
    /// σ x, LSB 1/128 NM.
    pub sigma_x_m: f64,
    /// σ y, LSB 1/128 NM.
    pub sigma_y_m: f64,
    /// σ ground speed, LSB 2⁻¹⁴ NM/s.
    pub sigma_v_mps: f64,
    /// σ heading, LSB 360°/2¹².
    pub sigma_h_rad: f64,
}

impl Item for TrackQuality {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let [a, b, c, e] = fixed::<4>(bytes)?;
        Ok(TrackQuality {
            sigma_x_m: f64::from(a) * CART_LSB_M,
            sigma_y_m: f64::from(b) * CART_LSB_M,
            sigma_v_mps: f64::from(c) * SPEED_LSB_MPS,
            sigma_h_rad: f64::from(e) * TURN_RAD / 4096.0,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        const N: &str = "I048/210";
        out.push(q_unsigned(N, "sigma_x_m", self.sigma_x_m, CART_LSB_M, 8)? as u8);
        out.push(q_unsigned(N, "sigma_y_m", self.sigma_y_m, CART_LSB_M, 8)? as u8);
        out.push(q_unsigned(N, "sigma_v_mps", self.sigma_v_mps, SPEED_LSB_MPS, 8)? as u8);
        out.push(q_unsigned(N, "sigma_h_rad", self.sigma_h_rad, TURN_RAD / 4096.0, 8)? as u8);
        Ok(())
    }
}

/// LSB of I048/110: 25 ft.
pub const HEIGHT_3D_LSB_M: f64 = 25.0 * FT_M;

/// I048/110 height measured by a 3D radar.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Height3d {
    /// Height, LSB 25 ft (7.62 m), signed 14 bits.
    pub height_m: f64,
}

impl Item for Height3d {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<2>(bytes)?);
        Ok(Height3d {
            height_m: signed(field(v, 0, 14), 14) as f64 * HEIGHT_3D_LSB_M,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        put_be(
            out,
            q_signed("I048/110", "height_m", self.height_m, HEIGHT_3D_LSB_M, 14)?,
            2,
        );
        Ok(())
    }
}

/// I048/230 communications/ACAS capability and flight status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct CommsAcas {
    /// COM: communications capability.
    pub com: u8,
    /// STAT: flight status.
    pub stat: u8,
    /// SI: SI/II transponder capability.
    pub si: u8,
    /// MSSC: Mode S specific service capability.
    pub mssc: u8,
    /// ARC: altitude reporting capability (0: 100 ft, 1: 25 ft).
    pub arc: u8,
    /// AIC: aircraft identification capability.
    pub aic: u8,
    /// B1A: BDS 1,0 bit 16.
    pub b1a: u8,
    /// B1B: BDS 1,0 bits 37–40.
    pub b1b: u8,
    /// Spare bit as received.
    #[serde(skip)]
    pub spare: u8,
}

impl Item for CommsAcas {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<2>(bytes)?);
        Ok(CommsAcas {
            com: field(v, 13, 3) as u8,
            stat: field(v, 10, 3) as u8,
            si: field(v, 9, 1) as u8,
            spare: field(v, 8, 1) as u8,
            mssc: field(v, 7, 1) as u8,
            arc: field(v, 6, 1) as u8,
            aic: field(v, 5, 1) as u8,
            b1a: field(v, 4, 1) as u8,
            b1b: field(v, 0, 4) as u8,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let v = u64::from(self.com & 7) << 13
            | u64::from(self.stat & 7) << 10
            | u64::from(self.si & 1) << 9
            | u64::from(self.spare & 1) << 8
            | u64::from(self.mssc & 1) << 7
            | u64::from(self.arc & 1) << 6
            | u64::from(self.aic & 1) << 5
            | u64::from(self.b1a & 1) << 4
            | u64::from(self.b1b & 0xF);
        put_be(out, v, 2);
        Ok(())
    }
}
