//! Reference trajectories: their final points per error model (and smoother), the latest
//! piece as a line, and the along-track errors against truth.

use survfuse_core::estimate::reference::ErrorModel;
use survfuse_ros::msg::ReferenceTrajectory;

use crate::error::VizError;
use crate::logger::Logger;
use crate::paths::entity_id;
use crate::style::{Layer, layer_style, plane_km};

impl Logger {
    /// A reference trajectory (one piece of a track): its points (and errors against truth),
    /// and the piece as the aircraft's current line.
    pub fn reference(&mut self, m: &ReferenceTrajectory) -> Result<(), VizError> {
        let id = entity_id(&m.target);
        let model = m.model.parse().unwrap_or(ErrorModel::Nacp);
        let latency = model == ErrorModel::Latency;
        let suffix = if m.smoothed {
            format!("{model}_rts")
        } else {
            model.to_string()
        };
        let layer = Layer::Reference {
            latency,
            rts: m.smoothed,
        };
        let path = format!("aircraft/{id}/reference/{suffix}");
        if !m.smoothed {
            let geo: Vec<(f64, f64)> = m
                .points
                .iter()
                .map(|p| (p.latitude_deg, p.longitude_deg))
                .collect();
            let plane: Vec<(f32, f32)> = m.points.iter().map(|p| plane_km(p.x_m, p.y_m)).collect();
            self.w.track(&path, layer, geo, plane, 1.0)?;
        }
        let truth = self.truth.take();
        // the truth aircraft, its plane and the radars' mean clock offset, once per message
        let tt = truth.as_ref().and_then(|t| {
            m.target
                .parse()
                .ok()
                .and_then(|k| survfuse_core::eval::truth_target(t, &k))
                .map(|a| (a, t.plane(), t.mean_radar_time_offset_s()))
        });
        let mut errors = Vec::new();
        for p in &m.points {
            let ns = self.day_ns(p.time_s);
            if self.w.point(
                layer,
                &path,
                ns,
                (p.latitude_deg, p.longitude_deg),
                (p.x_m, p.y_m),
            )? {
                *self
                    .counts
                    .reference_points
                    .entry(suffix.clone())
                    .or_default() += 1;
            }
            if let Some((a, tplane, dt)) = &tt
                && let Some(st) = a.trajectory.state(p.time_s - dt)
            {
                let tp = survfuse_core::eval::to_plane(tplane, &self.o.plane, &st.position);
                let (along, _) = survfuse_core::estimate::cv::to_along_cross(
                    st.track_rad,
                    p.x_m - tp.x_m,
                    p.y_m - tp.y_m,
                );
                errors.push((ns, along));
            }
        }
        self.truth = truth;
        let (c, _) = layer_style(layer);
        let epath = format!("errors/along_track/{suffix}");
        for (ns, e) in errors {
            self.w
                .marker(&epath, &format!("{suffix} along-track error [m]"), c, ns, e)?;
            self.counts.error_points += 1;
        }
        Ok(())
    }
}
