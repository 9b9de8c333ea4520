//! `adsb_latency_corrector`: Segments (straight sections and whole tracks) and the latched
//! SensorBias in; LatencyEstimate per aircraft and ReferenceTrajectory per aircraft, model
//! (NACp, latency) and variant (filter, smoother) out.
//!
//! While the input runs, a track that arrives when biases are known gets provisional
//! results (`final` false); at the end of the input, with the final biases, every aircraft's
//! results are computed again in a fixed order and published with `final` true. A restarted
//! node picks the latched biases up and goes on with the tracks that arrive after it.
//! Parameters: `reference_sigma_accel_mps2` (default 6), `results_json` (write the final
//! biases, UL and reference trajectories there as JSON), `end_after` (default
//! `track_association`, `radar_bias_estimator`), `eos_timeout_s`, and the common ones.

use std::collections::BTreeMap;
use std::time::Duration;

use super::runtime::{Common, Counters, NodeContext, NodeReport, eos_watch};
use crate::associate::{Segment as CoreSegment, Track, TrackKey};
use crate::asterix::item::DataSourceId;
use crate::estimate::bias::SensorBias as CoreBias;
use crate::estimate::latency::{self, LatencyParams};
use crate::estimate::noise::RadarNoise;
use crate::estimate::reference::{self, ErrorModel, ReferenceParams};
use crate::ros::convert::{self, from_segment, from_sensor_bias};
use crate::ros::msg::{LatencyEstimate, ReferenceTrajectory, Segment, SensorBias, StreamStatus};
use crate::ros::topics;

struct Outputs<'a> {
    lat: &'a super::bus::Publisher<LatencyEstimate>,
    refs: &'a super::bus::Publisher<ReferenceTrajectory>,
    /// Final results, kept for `results_json`.
    kept: Option<std::sync::Mutex<(Vec<LatencyEstimate>, Vec<ReferenceTrajectory>)>>,
}

#[allow(clippy::too_many_arguments)]
async fn compute(
    keys: &[TrackKey],
    straight: &BTreeMap<TrackKey, Vec<CoreSegment>>,
    tracks: &BTreeMap<TrackKey, Track>,
    biases: &[CoreBias],
    noise: &BTreeMap<DataSourceId, RadarNoise>,
    lp: &LatencyParams,
    rp: &ReferenceParams,
    common: &Common,
    is_final: bool,
    out: &Outputs<'_>,
    counters: &mut Counters,
) -> anyhow::Result<()> {
    for key in keys {
        let segs: Vec<CoreSegment> = straight.get(key).cloned().unwrap_or_default();
        let ul = latency::estimate(&segs, biases, noise, lp)
            .into_iter()
            .next();
        let end = tracks
            .get(key)
            .and_then(|t| t.reports.last())
            .map_or(0.0, |r| r.t_s);
        if let Some(l) = &ul {
            let m = convert::latency(l, is_final, common.date_days, end);
            if is_final && let Some(Ok(mut k)) = out.kept.as_ref().map(|k| k.lock()) {
                k.0.push(m.clone());
            }
            out.lat.publish(m).await?;
            counters.sent(out.lat.topic());
        }
        if let Some(t) = tracks.get(key) {
            for model in [ErrorModel::Nacp, ErrorModel::Latency] {
                let Some((f, s)) = reference::build(t, biases, noise, ul.as_ref(), model, rp)
                else {
                    continue;
                };
                for r in [f, s] {
                    let m = convert::reference(&r, is_final, common.date_days, &common.plane);
                    if is_final && let Some(Ok(mut k)) = out.kept.as_ref().map(|k| k.lock()) {
                        k.1.push(m.clone());
                    }
                    out.refs.publish(m).await?;
                    counters.sent(out.refs.topic());
                }
            }
        }
    }
    Ok(())
}

/// Runs the node.
pub async fn run(ctx: NodeContext) -> anyhow::Result<NodeReport> {
    let a = &ctx.args;
    let common = Common::from_args(a)?;
    let lp = LatencyParams::default();
    let rp = ReferenceParams {
        sigma_accel_mps2: a.f64("reference_sigma_accel_mps2")?.unwrap_or(6.0),
        ..Default::default()
    };
    let mut segs_in = ctx.bus.subscriber::<Segment>(topics::SEGMENTS)?;
    let mut bias_in = ctx.bus.subscriber::<SensorBias>(topics::SENSOR_BIAS)?;
    let mut status_in = ctx.bus.subscriber::<StreamStatus>(topics::STATUS)?;
    let lat_out = ctx.bus.publisher::<LatencyEstimate>(topics::LATENCY)?;
    let ref_out = ctx
        .bus
        .publisher::<ReferenceTrajectory>(topics::REFERENCE)?;
    let status = ctx.bus.publisher::<StreamStatus>(topics::STATUS)?;
    let want = a.u64("wait_for_subscribers")?.unwrap_or(0) as usize;
    let startup = Duration::from_secs_f64(a.f64("startup_timeout_s")?.unwrap_or(30.0));
    let mut eos = eos_watch(a, &["track_association", "radar_bias_estimator"])?;
    let seg_topic = segs_in.topic().to_string();
    let mut counters = Counters::default();
    let node = a.name.clone();
    let mut straight: BTreeMap<TrackKey, Vec<CoreSegment>> = BTreeMap::new();
    let mut tracks: BTreeMap<TrackKey, Track> = BTreeMap::new();
    let mut biases: Option<(Vec<CoreBias>, BTreeMap<DataSourceId, RadarNoise>, bool)> = None;
    let mut malformed = 0u64;
    let mut missing_at_end = 0u64;
    let mut tick = tokio::time::interval(Duration::from_millis(200));
    let results_json = a.path("results_json");
    let out = Outputs {
        lat: &lat_out,
        refs: &ref_out,
        kept: results_json
            .as_ref()
            .map(|_| std::sync::Mutex::new((Vec::new(), Vec::new()))),
    };
    let mut last_bias_msg: Option<SensorBias> = None;
    if want > 0 {
        lat_out.wait_for_subscribers(want, startup).await;
    }
    loop {
        tokio::select! {
            _ = ctx.shutdown.cancelled() => break,
            m = segs_in.recv() => match m {
                Some(m) => {
                    counters.got(&seg_topic);
                    match from_segment(&m) {
                        Ok(Ok(seg)) => straight.entry(seg.key).or_default().push(seg),
                        Ok(Err(track)) => {
                            let key = track.key;
                            tracks.insert(key, track);
                            if let Some((b, n, _)) = &biases {
                                compute(&[key], &straight, &tracks, b, n, &lp, &rp, &common, false, &out, &mut counters).await?;
                            }
                        }
                        Err(e) => {
                            malformed += 1;
                            tracing::warn!("{node}: skipped a segment: {e}");
                        }
                    }
                }
                None => break,
            },
            m = bias_in.recv() => {
                if let Some(m) = m {
                    counters.got(bias_in.topic());
                    let (b, n) = from_sensor_bias(&m);
                    if biases.is_none() {
                        tracing::info!("{node}: first sensor biases: {} radars, {} trajectories, final {}", b.len(), m.trajectories, m.r#final);
                    }
                    biases = Some((b, n, m.r#final));
                    last_bias_msg = Some(m);
                }
            }
            s = status_in.recv() => {
                if let Some(s) = s {
                    eos.on_status(s);
                }
            }
            _ = tick.tick() => {}
        }
        let have_final = biases.as_ref().is_some_and(|b| b.2);
        if have_final && let Some(missing) = eos.ready(&counters.received, &[seg_topic.as_str()]) {
            missing_at_end = missing.values().sum();
            break;
        }
    }
    for v in straight.values_mut() {
        v.sort_by_key(|s| s.index);
    }
    let keys: Vec<TrackKey> = tracks.keys().copied().collect();
    let lost_biases = biases.is_none();
    if let Some((b, n, _)) = &biases {
        compute(
            &keys,
            &straight,
            &tracks,
            b,
            n,
            &lp,
            &rp,
            &common,
            true,
            &out,
            &mut counters,
        )
        .await?;
    } else {
        tracing::error!("{node}: no sensor biases received; nothing computed");
    }
    if let (Some(path), Some(kept)) = (&results_json, &out.kept) {
        let (lat, refs) = kept.lock().map(|k| k.clone()).unwrap_or_default();
        let doc =
            serde_json::json!({"sensor_bias": last_bias_msg, "latency": lat, "reference": refs});
        std::fs::write(path, serde_json::to_string(&doc)? + "\n")
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    }
    counters.dropped += missing_at_end;
    counters.errors += malformed + segs_in.malformed + bias_in.malformed + status_in.malformed;
    let summary = format!(
        "{} tracks, {} latency estimates, {} reference trajectories",
        tracks.len(),
        counters
            .published
            .get(lat_out.topic())
            .copied()
            .unwrap_or(0),
        counters
            .published
            .get(ref_out.topic())
            .copied()
            .unwrap_or(0)
    );
    // the data time reached: the end of the last track
    let end_s = tracks
        .values()
        .filter_map(|t| t.reports.last().map(|r| r.t_s))
        .fold(0.0, f64::max);
    let linger = Duration::from_secs_f64(a.f64("linger_s")?.unwrap_or(2.0));
    super::runtime::publish_final(
        &ctx.bus,
        &status,
        counters.status(&node, 1.0, true, summary.clone(), common.date_days, end_s),
        linger,
    )
    .await?;
    Ok(NodeReport {
        node,
        lost_data: missing_at_end > 0
            || malformed + segs_in.malformed + bias_in.malformed + status_in.malformed > 0
            || lost_biases,
        summary,
    })
}
