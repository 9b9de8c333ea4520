//! The scenario's truth: its sensors, the aircraft's trajectories at 1 Hz and as lines,
//! and their true UL in the aircraft table; the true biases and errors against truth are
//! logged with the estimates.

use survfuse_core::sim::truth::Truth;

use crate::error::VizError;
use crate::logger::Logger;
use crate::paths;
use crate::style::{Layer, plane_km};

impl Logger {
    /// The scenario's truth: trajectories at 1 Hz and as lines, sensors, true biases and UL.
    pub fn truth(&mut self, truth: Truth) -> Result<(), VizError> {
        let tplane = truth.plane();
        for r in &truth.radars {
            self.sensor(
                &format!("radar/{}", paths::sensor_key(r.sac, r.sic)),
                r.lat_deg,
                r.lon_deg,
                &r.name,
            )?;
        }
        for (id, p) in &truth.adsb_stations {
            self.sensor(
                &format!("adsb_station/{}", paths::sensor_key(id.sac, id.sic)),
                p.lat_deg(),
                p.lon_deg(),
                "ADS-B",
            )?;
        }
        for t in &truth.aircraft {
            let key = match t.address {
                Some(a) => paths::address_key(a),
                None => continue,
            };
            let path = format!("aircraft/{key}/truth");
            let (t0, t1) = (t.trajectory.start_s(), t.trajectory.end_s());
            let mut line_geo = Vec::new();
            let mut line_plane = Vec::new();
            let mut s = t0.ceil();
            while s <= t1 {
                if let Some(st) = t.trajectory.state(s) {
                    let p = survfuse_core::eval::to_plane(&tplane, &self.o.plane, &st.position);
                    let g = self.o.plane.unproject(&p, 0.0);
                    let ns = self.day_ns(s);
                    if self.w.point(
                        Layer::Truth,
                        &path,
                        ns,
                        (g.lat_deg(), g.lon_deg()),
                        (p.x_m, p.y_m),
                    )? {
                        self.counts.truth_points += 1;
                    }
                    line_geo.push((g.lat_deg(), g.lon_deg()));
                    line_plane.push(plane_km(p.x_m, p.y_m));
                }
                s += 1.0;
            }
            self.w
                .track(&path, Layer::Truth, line_geo, line_plane, 0.5)?;
            let row = self.aircraft.entry(key.clone()).or_default();
            row.address = key.to_ascii_uppercase();
            if let Some(cs) = &t.info.callsign {
                row.callsign = cs.clone();
            }
            if t.info.adsb {
                row.truth_ul_s = Some(t.info.latency_s - truth.mean_radar_time_offset_s());
            }
        }
        self.truth = Some(truth);
        self.table_dirty = true;
        Ok(())
    }
}
