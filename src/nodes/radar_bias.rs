//! `radar_bias_estimator`: straight Segments in, TrajectoryBias (one per section) and
//! SensorBias (latched; updated after each section, final at the end) out.
//!
//! At the end of the input every section is estimated again, in a fixed order, with the
//! radar noise from all of them, so that the final biases do not depend on arrival order.
//! Parameters: `combine` (`information` | `thesis`), `use_adsb` (the ADS-B-referenced
//! variant), `end_after` (default `track_association`), `eos_timeout_s`, `wait_for_subscribers`
//! (of the biases, default 1), `startup_timeout_s`, and the common ones.

use std::time::Duration;

use super::runtime::{Common, Counters, NodeContext, NodeReport, eos_watch};
use crate::associate::Segment as CoreSegment;
use crate::estimate::bias::{self, BiasParams, Combine};
use crate::estimate::noise::{self, NoiseOptions};
use crate::ros::convert::{self, from_segment};
use crate::ros::msg::{Segment, SensorBias, StreamStatus, TrajectoryBias};
use crate::ros::topics;

/// Runs the node.
pub async fn run(ctx: NodeContext) -> anyhow::Result<NodeReport> {
    let a = &ctx.args;
    let common = Common::from_args(a)?;
    let method = match a.str("combine").as_deref() {
        None | Some("information") => Combine::Information,
        Some("thesis") => Combine::Thesis,
        Some(other) => anyhow::bail!("parameter combine: '{other}' (information or thesis)"),
    };
    let params = BiasParams {
        use_adsb: a.bool("use_adsb")?.unwrap_or(false),
        ..Default::default()
    };
    let want = a.u64("wait_for_subscribers")?.unwrap_or(1) as usize;
    let startup = Duration::from_secs_f64(a.f64("startup_timeout_s")?.unwrap_or(30.0));
    let mut segs_in = ctx.bus.subscriber::<Segment>(topics::SEGMENTS)?;
    let mut status_in = ctx.bus.subscriber::<StreamStatus>(topics::STATUS)?;
    let traj_out = ctx
        .bus
        .publisher::<TrajectoryBias>(topics::TRAJECTORY_BIAS)?;
    let bias_out = ctx.bus.publisher::<SensorBias>(topics::SENSOR_BIAS)?;
    let status = ctx.bus.publisher::<StreamStatus>(topics::STATUS)?;
    let mut eos = eos_watch(a, &["track_association"])?;
    let seg_topic = segs_in.topic().to_string();
    let mut counters = Counters::default();
    let node = a.name.clone();
    let mut segments: Vec<CoreSegment> = Vec::new();
    let mut provisional = Vec::new();
    let mut malformed = 0u64;
    let mut waited = false;
    let mut missing_at_end = 0u64;
    let mut tick = tokio::time::interval(Duration::from_millis(200));
    let method_name = match method {
        Combine::Information => "information",
        Combine::Thesis => "thesis_weighted_mean",
    };
    loop {
        tokio::select! {
            _ = ctx.shutdown.cancelled() => break,
            m = segs_in.recv() => match m {
                Some(m) => {
                    counters.got(&seg_topic);
                    match from_segment(&m) {
                        Ok(Ok(seg)) => {
                            if !waited {
                                waited = true;
                                bias_out.wait_for_subscribers(want, startup).await;
                            }
                            segments.push(seg);
                            // provisional: this section with the noise known so far, combined
                            // with the earlier sections' estimates as they were (the final
                            // result re-estimates every section with the final noise)
                            let nz = noise::estimate(&segments, &NoiseOptions::default());
                            if let Some(tb) = segments.last().and_then(|s| bias::estimate_trajectory(s, &nz, &params)) {
                                traj_out.publish(convert::trajectory_bias(&tb, common.date_days)).await?;
                                counters.sent(traj_out.topic());
                                provisional.push(tb);
                            }
                            let trajs = &provisional;
                            let sb = bias::combine(trajs, method);
                            bias_out.publish(convert::sensor_bias(&sb, &nz, method_name, trajs.len(), false, common.date_days, m.end_s)).await?;
                            counters.sent(bias_out.topic());
                        }
                        Ok(Err(_track)) => {}
                        Err(e) => {
                            malformed += 1;
                            tracing::warn!("{node}: skipped a segment: {e}");
                        }
                    }
                }
                None => break,
            },
            s = status_in.recv() => {
                if let Some(s) = s {
                    eos.on_status(s);
                }
            }
            _ = tick.tick() => {}
        }
        if let Some(missing) = eos.ready(&counters.received, &[seg_topic.as_str()]) {
            missing_at_end = missing.values().sum();
            break;
        }
    }
    if !waited {
        bias_out.wait_for_subscribers(want, startup).await;
    }
    segments.sort_by_key(|x| (x.key, x.index));
    let nz = noise::estimate(&segments, &NoiseOptions::default());
    let trajs: Vec<_> = segments
        .iter()
        .filter_map(|s| bias::estimate_trajectory(s, &nz, &params))
        .collect();
    let sb = bias::combine(&trajs, method);
    let end_s = segments.iter().map(|s| s.t_end_s).fold(0.0, f64::max);
    bias_out
        .publish(convert::sensor_bias(
            &sb,
            &nz,
            method_name,
            trajs.len(),
            true,
            common.date_days,
            end_s,
        ))
        .await?;
    counters.sent(bias_out.topic());
    counters.dropped += missing_at_end;
    counters.errors += malformed + segs_in.malformed + status_in.malformed;
    let summary = format!(
        "{} straight sections, {} trajectory estimates, biases of {} radars",
        segments.len(),
        trajs.len(),
        sb.len()
    );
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
        lost_data: missing_at_end > 0 || malformed + segs_in.malformed + status_in.malformed > 0,
        summary,
    })
}
