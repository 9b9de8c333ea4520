//! Evaluation against simulated truth, and the tables and JSON the commands print.

use serde::Serialize;

use crate::estimate::bias::{RADAR_TERMS, SensorBias, TIME_TERM};
use crate::sim::truth::Truth;

/// One term of one radar, as printed and written to JSON.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BiasRow {
    /// `SAC/SIC`.
    pub sensor: String,
    /// Term name (SI unit in the name).
    pub term: &'static str,
    /// Estimate, SI.
    pub estimate: f64,
    /// σ, SI.
    pub sigma: f64,
    /// Trajectories used.
    pub trajectories: usize,
    /// Truth (time offset: minus the mean over the radars), SI.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truth: Option<f64>,
    /// Estimate − truth.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<f64>,
}

/// The convention the time offsets are reported in.
pub const TIME_CONVENTION: &str = "time_offset_s has zero mean over the radars: only differences of radar clocks are observable (truth is compared in the same frame: truth minus the mean truth offset over the radars)";

/// Rows of every term of every radar, with truth when given.
pub fn bias_rows(biases: &[SensorBias], truth: Option<&Truth>) -> Vec<BiasRow> {
    let mean_t = truth.map(|t| {
        // mean over the radars that were estimated, which is the frame of the estimates
        let ts: Vec<f64> = biases
            .iter()
            .filter_map(|b| {
                t.radars
                    .iter()
                    .find(|r| r.id() == b.sensor)
                    .map(|r| r.bias.time_offset_s)
            })
            .collect();
        if ts.is_empty() {
            0.0
        } else {
            ts.iter().sum::<f64>() / ts.len() as f64
        }
    });
    let mut out = Vec::new();
    for b in biases {
        let tr = truth.and_then(|t| t.radars.iter().find(|r| r.id() == b.sensor));
        for (k, term) in RADAR_TERMS.iter().enumerate() {
            let truth_v = tr.map(|r| {
                let v = [
                    r.bias.range_bias_m,
                    r.bias.range_gain,
                    r.bias.azimuth_bias_rad,
                    r.bias.eccentricity_sin_rad,
                    r.bias.eccentricity_cos_rad,
                    r.bias.time_offset_s,
                ];
                v[k] - if k == TIME_TERM {
                    mean_t.unwrap_or(0.0)
                } else {
                    0.0
                }
            });
            out.push(BiasRow {
                sensor: b.sensor.to_string(),
                term,
                estimate: b.estimate[k],
                sigma: b.sigma[k],
                trajectories: b.trajectories,
                truth: truth_v,
                error: truth_v.map(|t| b.estimate[k] - t),
            });
        }
    }
    out
}

/// A term's value in the unit used for display, with the unit.
pub fn display_unit(term: &str, v: f64) -> (f64, &'static str) {
    match term {
        "range_gain" => (v * 1e6, "ppm"),
        "azimuth_bias_rad" | "eccentricity_sin_rad" | "eccentricity_cos_rad" => {
            (v.to_degrees(), "°")
        }
        "time_offset_s" => (v * 1e3, "ms"),
        _ => (v, "m"),
    }
}

/// A text table of bias rows.
pub fn bias_table(title: &str, rows: &[BiasRow]) -> String {
    use std::fmt::Write as _;
    let mut t = String::new();
    let _ = writeln!(t, "{title}");
    let with_truth = rows.iter().any(|r| r.truth.is_some());
    let _ = write!(
        t,
        "  {:<8} {:<22} {:>12} {:>10}",
        "sensor", "term", "estimate", "σ"
    );
    if with_truth {
        let _ = write!(t, " {:>12} {:>10}", "truth", "error");
    }
    let _ = writeln!(t, "  unit  trajectories");
    for r in rows {
        let (e, unit) = display_unit(r.term, r.estimate);
        let (s, _) = display_unit(r.term, r.sigma);
        let _ = write!(
            t,
            "  {:<8} {:<22} {:>12.4} {:>10.4}",
            r.sensor, r.term, e, s
        );
        if with_truth {
            match (r.truth, r.error) {
                (Some(tv), Some(ev)) => {
                    let _ = write!(
                        t,
                        " {:>12.4} {:>10.4}",
                        display_unit(r.term, tv).0,
                        display_unit(r.term, ev).0
                    );
                }
                _ => {
                    let _ = write!(t, " {:>12} {:>10}", "-", "-");
                }
            }
        }
        let _ = writeln!(t, "  {unit:<4}  {}", r.trajectories);
    }
    t
}
