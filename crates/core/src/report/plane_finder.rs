//! The system reference point found in the data when none is configured.

use std::collections::BTreeMap;

use survfuse_asterix::item::DataSourceId;
use survfuse_asterix::{Decoder, Record};

use crate::geo::Geodetic;
use crate::sensors::Sensors;

/// Finds a system reference point in the data when none is configured: the centroid of the
/// radars' positions their CAT034 I120 announce, else of the first ADS-B positions. It looks at
/// the first minute of data (or 20 000 datagrams) so that every radar has sent a north marker
/// with its position; the caller holds those datagrams back and replays them once the plane
/// is fixed.
#[derive(Debug)]
pub struct PlaneFinder {
    decoder: Decoder,
    radars: BTreeMap<DataSourceId, (f64, f64)>,
    adsb: (f64, f64, u64),
    times: (f64, f64),
    /// Datagrams looked at.
    pub datagrams: u64,
}

impl Default for PlaneFinder {
    fn default() -> Self {
        PlaneFinder {
            decoder: Decoder::default(),
            radars: BTreeMap::new(),
            adsb: (0.0, 0.0, 0),
            times: (f64::MAX, f64::MIN),
            datagrams: 0,
        }
    }
}

impl PlaneFinder {
    /// Data time a finder looks at before it decides, s.
    pub const SPAN_S: f64 = 60.0;
    /// Datagrams it looks at, at most.
    pub const MAX_DATAGRAMS: u64 = 20_000;

    /// Looks at the start of `source`: its datagrams until [`PlaneFinder::enough`].
    pub fn look_at(
        &mut self,
        source: &mut dyn survfuse_asterix::source::DatagramSource,
    ) -> Result<(), survfuse_asterix::source::SourceError> {
        source.run(&mut |d| {
            self.push(d.payload);
            if self.enough() {
                std::ops::ControlFlow::Break(())
            } else {
                std::ops::ControlFlow::Continue(())
            }
        })?;
        Ok(())
    }

    /// Looks at one datagram.
    pub fn push(&mut self, data: &[u8]) {
        self.datagrams += 1;
        let (radars, adsb, times) = (&mut self.radars, &mut self.adsb, &mut self.times);
        let mut time = |t: f64| {
            times.0 = times.0.min(t);
            times.1 = times.1.max(t);
        };
        self.decoder.decode(
            data,
            0,
            |r| match r.record {
                Record::Cat034(c) => {
                    if let (Some(id), Some(p)) = (c.i010, c.i120)
                        && p.latitude_deg.is_finite()
                        && p.longitude_deg.is_finite()
                    {
                        radars.insert(id, (p.latitude_deg, p.longitude_deg));
                    }
                    if let Some(t) = c.i030 {
                        time(t.time_of_day_s);
                    }
                }
                Record::Cat048(c) => {
                    if let Some(t) = c.i140 {
                        time(t.time_of_day_s);
                    }
                }
                Record::Cat021(c) => {
                    let pos = c
                        .i131
                        .map(|p| (p.latitude_deg, p.longitude_deg))
                        .or(c.i130.map(|p| (p.latitude_deg, p.longitude_deg)));
                    if let Some((lat, lon)) = pos
                        && lat.abs() <= 90.0
                        && lon.abs() <= 180.0
                        && adsb.2 < 10_000
                    {
                        adsb.0 += lat;
                        adsb.1 += lon;
                        adsb.2 += 1;
                    }
                    if let Some(t) = c.i071.or(c.i073) {
                        time(t.time_of_day_s);
                    }
                }
                _ => {}
            },
            |_| {},
        );
    }

    /// Whether it has seen enough to decide.
    pub fn enough(&self) -> bool {
        self.datagrams >= Self::MAX_DATAGRAMS
            || (self.times.1 > self.times.0 && self.times.1 - self.times.0 >= Self::SPAN_S)
    }

    /// The reference point and how it was found: the sensor table's positions if it has any,
    /// else the radars' CAT034 I120, else the ADS-B positions seen; `None` if nothing places it.
    pub fn decide(&self, sensors: &Sensors) -> Option<(Geodetic, String)> {
        let mean = |v: &[(f64, f64)]| {
            let n = v.len() as f64;
            Geodetic::from_degrees(
                v.iter().map(|p| p.0).sum::<f64>() / n,
                v.iter().map(|p| p.1).sum::<f64>() / n,
                0.0,
            )
        };
        if !sensors.is_empty() {
            let v: Vec<(f64, f64)> = sensors.iter().map(|s| (s.lat_deg, s.lon_deg)).collect();
            return Some((
                mean(&v),
                format!("centroid of the {} sensors of the sensor table", v.len()),
            ));
        }
        if !self.radars.is_empty() {
            let v: Vec<(f64, f64)> = self.radars.values().copied().collect();
            return Some((
                mean(&v),
                format!(
                    "centroid of {} radar(s) placed by their CAT034 I120 ({})",
                    v.len(),
                    self.radars
                        .keys()
                        .map(|k| k.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        if self.adsb.2 > 0 {
            let n = self.adsb.2 as f64;
            return Some((
                Geodetic::from_degrees(self.adsb.0 / n, self.adsb.1 / n, 0.0),
                format!("centroid of the first {} ADS-B positions", self.adsb.2),
            ));
        }
        None
    }
}
