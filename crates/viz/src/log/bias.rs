//! Radar biases over time: each radar's six terms as estimate ± σ (and the truth when
//! known) under `bias/{term}/{sac}_{sic}`, and each trajectory's estimate as points.

use re_sdk_types::components::Color;
use survfuse_core::estimate::bias::RADAR_TERMS;
use survfuse_ros::msg::{SensorBias, TrajectoryBias};

use crate::error::VizError;
use crate::logger::Logger;
use crate::paths;
use crate::style::{radar_rgb, term_display};

impl Logger {
    /// The sensor biases: estimate ± σ per radar and term, and the truth when known.
    pub fn sensor_bias(&mut self, m: &SensorBias) -> Result<(), VizError> {
        self.counts.sensor_bias += 1;
        let ns = self.ns(m.header.stamp.unix_s());
        let truth: Vec<(String, [f64; 6])> = self
            .truth
            .as_ref()
            .map(|t| {
                let mean = t.mean_radar_time_offset_s();
                t.radars
                    .iter()
                    .map(|r| {
                        let b = &r.bias;
                        (
                            paths::sensor_key(r.sac, r.sic),
                            [
                                b.range_bias_m,
                                b.range_gain,
                                b.azimuth_bias_rad,
                                b.eccentricity_sin_rad,
                                b.eccentricity_cos_rad,
                                b.time_offset_s - mean,
                            ],
                        )
                    })
                    .collect()
            })
            .unwrap_or_default();
        for r in &m.radars {
            let radar = paths::sensor_key(r.sac, r.sic);
            let (cr, cg, cb) = radar_rgb(&self.radars, &radar);
            for (i, term) in RADAR_TERMS.iter().enumerate() {
                let (f, unit, _) = term_display(i);
                let base = format!("bias/{term}/{radar}");
                let (e, s) = (r.estimate[i] * f, r.sigma[i] * f);
                let name = format!("{} {radar} [{unit}]", term_display(i).2);
                self.w
                    .series_style(&base, &name, Color::from_rgb(cr, cg, cb), 2.0)?;
                self.w.scalar(&base, ns, e)?;
                for (suffix, v) in [("plus_sigma", e + s), ("minus_sigma", e - s)] {
                    let p = format!("{base}/{suffix}");
                    self.w.series_style(
                        &p,
                        &format!("{radar} {suffix}"),
                        Color::from_unmultiplied_rgba(cr, cg, cb, 110),
                        1.0,
                    )?;
                    self.w.scalar(&p, ns, v)?;
                }
                if let Some((_, tv)) = truth.iter().find(|(n, _)| *n == radar) {
                    let p = format!("{base}/truth");
                    self.w.series_style(
                        &p,
                        &format!("{radar} truth"),
                        Color::from_rgb(20, 20, 20),
                        1.0,
                    )?;
                    self.w.scalar(&p, ns, tv[i] * f)?;
                }
            }
        }
        Ok(())
    }

    /// One trajectory's radar biases, as points around the combined estimate.
    pub fn trajectory_bias(&mut self, m: &TrajectoryBias) -> Result<(), VizError> {
        self.counts.trajectory_bias += 1;
        let ns = self.day_ns(m.end_s);
        for (k, name) in m.terms.iter().enumerate() {
            let Some((radar, term)) = name.split_once(':') else {
                continue;
            };
            let Some(i) = RADAR_TERMS.iter().position(|t| *t == term) else {
                continue;
            };
            let radar = radar.replace('/', "_");
            let Some(v) = m.estimate.get(k) else {
                continue;
            };
            let (f, _, _) = term_display(i);
            let (cr, cg, cb) = radar_rgb(&self.radars, &radar);
            self.w.marker(
                &format!("bias/{term}/{radar}/trajectories"),
                &format!("{radar} per trajectory"),
                Color::from_unmultiplied_rgba(cr, cg, cb, 150),
                ns,
                v * f,
            )?;
        }
        Ok(())
    }
}
