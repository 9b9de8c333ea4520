//! The point layers of the air picture: radar plots (a layer per radar), ADS-B reports and
//! system tracks (a layer per aircraft), on the map and the plane.

use survfuse_core::geo::PlanePoint;
use survfuse_ros::msg::{AdsbReport, RadarPlot, SystemTrack};

use crate::error::VizError;
use crate::logger::Logger;
use crate::paths;
use crate::style::Layer;

impl Logger {
    /// A radar plot.
    pub fn plot(&mut self, m: &RadarPlot) -> Result<(), VizError> {
        let radar = paths::sensor_key(m.sac, m.sic);
        let i = match self.radars.iter().position(|r| *r == radar) {
            Some(i) => i,
            None => {
                self.radars.push(radar.clone());
                self.radars.len() - 1
            }
        };
        let ns = self.ns(m.header.stamp.unix_s());
        let g = self.o.plane.unproject(
            &PlanePoint {
                x_m: m.x_m,
                y_m: m.y_m,
            },
            0.0,
        );
        if self.w.point(
            Layer::Plots(i),
            &format!("radar/{radar}/plots"),
            ns,
            (g.lat_deg(), g.lon_deg()),
            (m.x_m, m.y_m),
        )? {
            self.counts.plots += 1;
        }
        Ok(())
    }

    /// An ADS-B report.
    pub fn adsb(&mut self, m: &AdsbReport) -> Result<(), VizError> {
        let key = if m.has_target_address {
            paths::address_key(m.target_address)
        } else {
            format!("a{:04o}", m.mode_3a)
        };
        let ns = self.ns(m.header.stamp.unix_s());
        if self.w.point(
            Layer::Adsb,
            &format!("aircraft/{key}/adsb"),
            ns,
            (m.latitude_deg, m.longitude_deg),
            (m.x_m, m.y_m),
        )? {
            self.counts.adsb += 1;
        }
        if !m.callsign.is_empty() && m.has_target_address {
            let row = self.aircraft.entry(key.clone()).or_default();
            if row.callsign != m.callsign {
                row.callsign = m.callsign.clone();
                row.address = format!("{:06X}", m.target_address);
                self.table_dirty = true;
            }
        }
        Ok(())
    }

    /// A system track at an output instant: a point of the aircraft's `track` layer, on the
    /// map and on the plane.
    pub fn system_track(&mut self, m: &SystemTrack) -> Result<(), VizError> {
        let key = if m.has_target_address {
            paths::address_key(m.target_address)
        } else {
            format!("t{}", m.track_number)
        };
        let ns = self.ns(m.header.stamp.unix_s());
        if self.w.point(
            Layer::Tracks,
            &format!("aircraft/{key}/track"),
            ns,
            (m.latitude_deg, m.longitude_deg),
            (m.x_m, m.y_m),
        )? {
            self.counts.tracks += 1;
        }
        if self.tracks.update(m, ns) {
            self.log_tracks_table(ns)?;
        }
        Ok(())
    }
}
