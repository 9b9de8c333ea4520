//! The gross-error screen: reports no error model explains (a position jump, a time stamp
//! gone back, a radar plot far off its aircraft's ADS-B track), left out before any filter
//! sees them, whatever the model's confidence.

use std::collections::BTreeMap;

use crate::report::Report;
use survfuse_asterix::item::DataSourceId;

/// Limits of the screen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrossErrorLimits {
    /// A report farther than this from the line between its sensor's previous and next
    /// reports (m), or than a turn of [`Self::accel_mps2`] could take it, and farther than
    /// either neighbour is from its own line, is left out. Infinite: no screening.
    pub position_m: f64,
    /// The largest acceleration the screen allows for, m/s².
    pub accel_mps2: f64,
    /// A radar plot farther than this from its aircraft's ADS-B track is left out too, m
    /// (uncorrected radar biases stay well within it; infinite: no such check).
    pub radar_m: f64,
}

impl Default for GrossErrorLimits {
    fn default() -> Self {
        GrossErrorLimits {
            position_m: 500.0,
            accel_mps2: 20.0,
            radar_m: 1000.0,
        }
    }
}

/// Which of `reports` (time-sorted) pass the gross-error screen of `p`: per sensor, each interior report against the line
/// between its kept neighbours, the worst of a run of suspects first, three passes.
pub fn screen_gross_errors(reports: &[Report], p: &GrossErrorLimits) -> Vec<bool> {
    let mut keep = vec![true; reports.len()];
    if !p.position_m.is_finite() {
        return keep;
    }
    let mut by_sensor: BTreeMap<DataSourceId, Vec<usize>> = BTreeMap::new();
    for (i, r) in reports.iter().enumerate() {
        by_sensor.entry(r.sensor).or_default().push(i);
    }
    for idx in by_sensor.values() {
        for _pass in 0..3 {
            let kept: Vec<usize> = idx.iter().copied().filter(|&i| keep[i]).collect();
            if kept.len() < 3 {
                break;
            }
            // residual of each interior report against its neighbours' line, and its limit
            let res: Vec<Option<(f64, f64)>> = (0..kept.len())
                .map(|k| {
                    if k == 0 || k + 1 == kept.len() {
                        return None;
                    }
                    let (a, c, b) = (
                        &reports[kept[k - 1]],
                        &reports[kept[k]],
                        &reports[kept[k + 1]],
                    );
                    let span = b.t_s - a.t_s;
                    if span.is_nan() || span <= 0.0 {
                        return None;
                    }
                    let f = (c.t_s - a.t_s) / span;
                    let x = a.position.x_m + f * (b.position.x_m - a.position.x_m);
                    let y = a.position.y_m + f * (b.position.y_m - a.position.y_m);
                    let limit = p.position_m.max(1.5 * p.accel_mps2 * span * span / 8.0);
                    Some(((c.position.x_m - x).hypot(c.position.y_m - y), limit))
                })
                .collect();
            let mut changed = false;
            for k in 0..kept.len() {
                let Some((r, limit)) = res[k] else { continue };
                let worse_than = |j: Option<usize>| {
                    j.and_then(|j| res.get(j).copied().flatten())
                        .is_none_or(|(rj, _)| r >= rj)
                };
                if r > limit && worse_than(k.checked_sub(1)) && worse_than(Some(k + 1)) {
                    keep[kept[k]] = false;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
    }
    // radar plots against the aircraft's own ADS-B track (dense, precise), where it brackets
    // them within a few seconds: a plot farther from it than radar biases can put it is out
    let adsb: Vec<&Report> = reports
        .iter()
        .zip(&keep)
        .filter(|(r, k)| **k && !r.is_radar())
        .map(|(r, _)| r)
        .collect();
    if adsb.len() >= 2 {
        for (r, k) in reports.iter().zip(keep.iter_mut()) {
            if !r.is_radar() || !*k {
                continue;
            }
            let j = adsb.partition_point(|a| a.t_s <= r.t_s);
            let (Some(a), Some(b)) = (j.checked_sub(1).and_then(|i| adsb.get(i)), adsb.get(j))
            else {
                continue;
            };
            let span = b.t_s - a.t_s;
            if span.is_nan() || span <= 0.0 || span > 5.0 {
                continue;
            }
            let f = (r.t_s - a.t_s) / span;
            let x = a.position.x_m + f * (b.position.x_m - a.position.x_m);
            let y = a.position.y_m + f * (b.position.y_m - a.position.y_m);
            if (r.position.x_m - x).hypot(r.position.y_m - y) > p.radar_m {
                *k = false;
            }
        }
    }
    keep
}
