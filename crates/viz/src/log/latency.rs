//! UL estimates: a series per aircraft in ms (and its true UL when known), and the
//! aircraft table's UL column.

use re_sdk_types::components::Color;
use survfuse_ros::msg::LatencyEstimate;

use crate::error::VizError;
use crate::logger::Logger;
use crate::paths::entity_id;
use crate::style::aircraft_rgb;

impl Logger {
    /// A UL estimate.
    pub fn latency(&mut self, m: &LatencyEstimate) -> Result<(), VizError> {
        self.counts.latency += 1;
        let id = entity_id(&m.target);
        let ns = self.ns(m.header.stamp.unix_s());
        let path = format!("latency/{id}");
        let label = if m.callsign.is_empty() {
            m.target.clone()
        } else {
            format!("{} {}", m.target, m.callsign)
        };
        let (r, g, b) = aircraft_rgb(&id);
        self.w
            .series_style(&path, &label, Color::from_rgb(r, g, b), 1.5)?;
        self.w.scalar(&path, ns, m.latency_s * 1e3)?;
        let row = self.aircraft.entry(id.clone()).or_default();
        row.address = m.target.clone();
        if !m.callsign.is_empty() {
            row.callsign = m.callsign.clone();
        }
        row.ul_s = Some((m.latency_s, m.sigma_s, m.r#final));
        let truth = row.truth_ul_s;
        self.table_dirty = true;
        if let Some(t) = truth {
            let p = format!("{path}/truth");
            self.w
                .series_style(&p, &format!("{label} truth"), Color::from_rgb(r, g, b), 0.5)?;
            self.w.scalar(&p, ns, t * 1e3)?;
        }
        Ok(())
    }
}
