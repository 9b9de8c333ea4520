//! System tracks as ASTERIX CAT062 edition 1.20 (EUROCONTROL ASTERIX Part 9, SDPS track
//! messages): what an ATC system takes from an SDPS.
//!
//! Items written, where known: I010 (the tracker's SAC/SIC), I015 (service), I070 (time of
//! track information), I105 (WGS-84 position), I100 (system-plane position), I185
//! (velocity), I060 (Mode 3/A), I380 ADR and ID (address, callsign), I040 (track number),
//! I080 (status: mono/multisensor, tentative, first and last message), I290 (update ages:
//! track, SSR/Mode S, ADS-B ES), I200 (mode of movement), I295 (measured flight level
//! age), I136 (measured flight level), I220 (rate of climb/descent), I245 (target
//! identification), I210 (acceleration of the turn), I340 (SID of the last radar), I500
//! (accuracies: APC, COV, ATV). Values beyond an item's range are clamped to it (ages, σ);
//! positions and rates out of range drop the item and are counted by the encoder's error.

use std::collections::{BTreeMap, BTreeSet};

use super::{TrackState, Turn};
use crate::geo::{PlanePoint, SystemPlane};
use survfuse_asterix::EncodeError;
use survfuse_asterix::cat062::{
    AircraftDerived, CartesianPosition, CartesianVelocity, Cat062Record, MeasuredFlightLevel,
    ServiceId, SystemTrackNumber, TrackMode3A, Wgs84Position,
};
use survfuse_asterix::item::{
    AircraftAddress, DataSourceId, Item, Mode3ACode, RawItem, TimeOfDay, put_be,
};

/// m/s → ft/min.
const MPS_TO_FPM: f64 = 60.0 / 0.3048;

/// Clamped unsigned quantisation.
fn uq(v: f64, lsb: f64, max: u64) -> u64 {
    if v.is_nan() || v <= 0.0 {
        return 0;
    }
    ((v / lsb).round() as u64).min(max)
}

/// Signed quantisation to `bits`, clamped.
fn sq(v: f64, lsb: f64, bits: u32) -> u64 {
    let max = (1i64 << (bits - 1)) - 1;
    let q = if v.is_finite() {
        ((v / lsb).round() as i64).clamp(-max - 1, max)
    } else {
        0
    };
    (q as u64) & ((1u64 << bits) - 1)
}

/// Turns system tracks into CAT062 records and data blocks.
#[derive(Debug, Clone)]
pub struct Cat062Writer {
    /// I010 of the records.
    pub source: DataSourceId,
    /// I015.
    pub service: u8,
    plane: SystemPlane,
    sent: BTreeSet<(u16, u64)>,
    last: BTreeMap<u16, TrackState>,
    /// Records written.
    pub records: u64,
}

impl Cat062Writer {
    /// A writer for tracks in `plane`, as SDPS `source`.
    pub fn new(plane: SystemPlane, source: DataSourceId, service: u8) -> Self {
        Cat062Writer {
            source,
            service,
            plane,
            sent: BTreeSet::new(),
            last: BTreeMap::new(),
            records: 0,
        }
    }

    /// The record of one track state; `last` marks the track's last message (I080 TSE).
    pub fn record(&mut self, t: &TrackState, last: bool) -> Result<Cat062Record, EncodeError> {
        let id = (t.number, t.created_s.to_bits());
        let first = self.sent.insert(id);
        if last {
            self.sent.remove(&id);
            self.last.remove(&t.number);
        } else {
            self.last.insert(t.number, t.clone());
        }
        let h = t.height_m.unwrap_or(0.0);
        let g = self.plane.unproject(
            &PlanePoint {
                x_m: t.position_m[0],
                y_m: t.position_m[1],
            },
            h,
        );
        let mut r = Cat062Record {
            i010: Some(self.source),
            i015: Some(ServiceId {
                service_id: self.service,
            }),
            i070: Some(TimeOfDay {
                time_of_day_s: t.t_s.rem_euclid(86_400.0),
            }),
            i105: Some(Wgs84Position {
                lat_deg: g.lat_deg(),
                lon_deg: g.lon_deg(),
            }),
            i100: Some(CartesianPosition {
                x_m: t.position_m[0],
                y_m: t.position_m[1],
            }),
            i185: Some(CartesianVelocity {
                vx_mps: t.velocity_mps[0],
                vy_mps: t.velocity_mps[1],
            }),
            i060: t.mode_3a.map(|c| TrackMode3A {
                mode_3a: Mode3ACode(c),
                ..Default::default()
            }),
            i380: None,
            i040: Some(SystemTrackNumber {
                track_number: t.number,
            }),
            i136: t.height_m.map(|h| MeasuredFlightLevel {
                pressure_altitude_m: h,
            }),
            raw_items: Vec::new(),
        };
        if t.address.is_some() || t.callsign.is_some() {
            let mut b = vec![
                if t.address.is_some() { 0x80 } else { 0 }
                    | if t.callsign.is_some() { 0x40 } else { 0 },
            ];
            if let Some(a) = t.address {
                AircraftAddress(a & 0xFF_FFFF).encode(&mut b)?;
            }
            if let Some(c) = &t.callsign {
                c.encode(&mut b)?;
            }
            r.i380 =
                Some(
                    AircraftDerived::decode(&b).map_err(|reason| EncodeError::BadRawItem {
                        item: "I062/380",
                        reason,
                    })?,
                );
        }
        let mut raw = |frn: u8, bytes: Vec<u8>| r.raw_items.push(RawItem { frn, bytes });
        let radar_age = t
            .sensors
            .iter()
            .filter(|s| s.2)
            .map(|s| s.1)
            .fold(f64::INFINITY, f64::min);
        let adsb_age = t
            .sensors
            .iter()
            .filter(|s| !s.2)
            .map(|s| s.1)
            .fold(f64::INFINITY, f64::min);
        let contributing = t.sensors.iter().filter(|s| s.1 <= 30.0).count();
        // FRN 13 I080: MON SPI MRH SRC(3) CNF FX | SIM TSE TSB FPC AFF STP KOS FX
        let o1 = u8::from(contributing <= 1) << 7 | u8::from(!t.confirmed) << 1 | 1;
        let o2 = u8::from(last) << 6 | u8::from(first) << 5;
        raw(13, vec![o1, o2]);
        // FRN 14 I290: TRK PSR SSR MDS ADS ES VDL FX — track, Mode S (radar) and ES ages
        let age = |a: f64| uq(a, 0.25, 255) as u8;
        let track_age = (t.t_s - t.last_update_s).max(0.0);
        let mut p = 0x80u8;
        let mut v = vec![age(track_age)];
        if radar_age.is_finite() {
            p |= 0x10;
            v.push(age(radar_age));
        }
        if adsb_age.is_finite() {
            p |= 0x04;
            v.push(age(adsb_age));
        }
        let mut i290 = vec![p];
        i290.extend(v);
        raw(14, i290);
        // FRN 15 I200: TRANS(2) LONG(2) VERT(2) ADF spare
        let trans = match t.turn {
            Turn::Straight => 0,
            Turn::Right => 1,
            Turn::Left => 2,
        };
        let vert = if t.vertical_rate_mps > 1.0 {
            1
        } else if t.vertical_rate_mps < -1.0 {
            2
        } else {
            0
        };
        raw(15, vec![trans << 6 | 3 << 4 | vert << 2]);
        // FRN 16 I295: MFL age only
        if t.height_m.is_some() {
            raw(16, vec![0x80, age(track_age)]);
        }
        // FRN 20 I220: rate of climb/descent, 6.25 ft/min
        let mut b = Vec::new();
        put_be(&mut b, sq(t.vertical_rate_mps * MPS_TO_FPM, 6.25, 16), 2);
        raw(20, b);
        // FRN 8 I210: acceleration of the turn (ω × v), 0.25 m/s²
        let (ax, ay) = (
            t.turn_rate_rad_s * t.velocity_mps[1],
            -t.turn_rate_rad_s * t.velocity_mps[0],
        );
        raw(8, vec![sq(ax, 0.25, 8) as u8, sq(ay, 0.25, 8) as u8]);
        // FRN 10 I245: STI 0 (downlinked) + callsign
        if let Some(c) = &t.callsign {
            let mut b = vec![0u8];
            c.encode(&mut b)?;
            raw(10, b);
        }
        // FRN 28 I340: SID of the radar updated last
        if let Some(s) = t
            .sensors
            .iter()
            .filter(|s| s.2)
            .min_by(|a, b| a.1.total_cmp(&b.1))
        {
            raw(28, vec![0x80, s.0.sac, s.0.sic]);
        }
        // FRN 27 I500: APC (σx, σy, 0.5 m), COV (sign·√|cov|, 0.5 m), ATV (σvx, σvy, 0.25 m/s)
        let c = &t.covariance;
        let mut b = vec![0xC4u8];
        put_be(&mut b, uq(c[0].max(0.0).sqrt(), 0.5, 65_535), 2);
        put_be(&mut b, uq(c[5].max(0.0).sqrt(), 0.5, 65_535), 2);
        put_be(&mut b, sq(c[1].signum() * c[1].abs().sqrt(), 0.5, 16), 2);
        b.push(uq(c[10].max(0.0).sqrt(), 0.25, 255) as u8);
        b.push(uq(c[15].max(0.0).sqrt(), 0.25, 255) as u8);
        raw(27, b);
        r.raw_items.sort_by_key(|x| x.frn);
        self.records += 1;
        Ok(r)
    }

    /// The last message (I080 TSE) of each of the deleted tracks that were put out.
    pub fn ended(&mut self, numbers: &[u16], t_s: f64) -> Vec<Cat062Record> {
        let mut out = Vec::new();
        for n in numbers {
            if let Some(mut s) = self.last.get(n).cloned() {
                s.t_s = t_s.max(s.t_s);
                if let Ok(r) = self.record(&s, true) {
                    out.push(r);
                }
            }
        }
        out
    }

    /// Data blocks of at most `max_len` octets (one UDP datagram each).
    pub fn blocks(records: &[Cat062Record], max_len: usize) -> Result<Vec<Vec<u8>>, EncodeError> {
        let mut blocks = Vec::new();
        let mut cur: Vec<u8> = Vec::new();
        let mut rec = Vec::new();
        for r in records {
            rec.clear();
            r.encode(&mut rec)?;
            if !cur.is_empty() && cur.len() + rec.len() > max_len {
                blocks.push(std::mem::take(&mut cur));
            }
            if cur.is_empty() {
                cur.extend_from_slice(&[62, 0, 0]);
            }
            cur.extend_from_slice(&rec);
        }
        if !cur.is_empty() {
            blocks.push(cur);
        }
        for b in &mut blocks {
            let len = u16::try_from(b.len()).map_err(|_| EncodeError::BadRawItem {
                item: "data block",
                reason: "longer than 65535 octets",
            })?;
            b[1..3].copy_from_slice(&len.to_be_bytes());
        }
        Ok(blocks)
    }
}
