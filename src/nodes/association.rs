//! `track_association`: RadarPlot and AdsbReport in, Segment out — for each track, its
//! straight sections (kind "straight") and then the whole track (kind "track").
//!
//! A track is cut and published when no report has joined it for `track_timeout_s` of data
//! time (default 300 s), and every remaining track at the end of the input.
//! Parameters: `track_timeout_s`, `min_radars`, `min_duration_s`, `max_heading_rate_deg_s`,
//! `wait_for_subscribers` (of the segments, default 2), `startup_timeout_s`, `end_after`
//! (default `asterix_ingest`), `eos_timeout_s`, and the common `reference_*`, `date`.

use std::time::Duration;

use super::runtime::{Common, Counters, NodeContext, NodeReport, eos_watch};
use crate::associate::{AssociationParams, Associator, SegmentParams, Track, segment};
use crate::ros::convert::{self, from_adsb_report, from_radar_plot};
use crate::ros::msg::{AdsbReport, RadarPlot, Segment, StreamStatus};
use crate::ros::topics;

/// Segmentation parameters from node parameters.
pub fn segment_params(
    a: &super::params::NodeArgs,
) -> Result<SegmentParams, super::params::ParamError> {
    let mut p = SegmentParams::default();
    if let Some(v) = a.u64("min_radars")? {
        p.min_radars = v as usize;
    }
    if let Some(v) = a.f64("min_duration_s")? {
        p.min_duration_s = v;
    }
    if let Some(v) = a.f64("max_heading_rate_deg_s")? {
        p.max_heading_rate_deg_s = v;
    }
    Ok(p)
}

/// Runs the node.
pub async fn run(ctx: NodeContext) -> anyhow::Result<NodeReport> {
    let a = &ctx.args;
    let common = Common::from_args(a)?;
    let seg_params = segment_params(a)?;
    let timeout_s = a.f64("track_timeout_s")?.unwrap_or(300.0);
    let want = a.u64("wait_for_subscribers")?.unwrap_or(2) as usize;
    let startup = Duration::from_secs_f64(a.f64("startup_timeout_s")?.unwrap_or(30.0));
    let mut plots = ctx.bus.subscriber::<RadarPlot>(topics::PLOTS)?;
    let mut adsb = ctx.bus.subscriber::<AdsbReport>(topics::ADSB)?;
    let mut status_in = ctx.bus.subscriber::<StreamStatus>(topics::STATUS)?;
    let segments = ctx.bus.publisher::<Segment>(topics::SEGMENTS)?;
    let status = ctx.bus.publisher::<StreamStatus>(topics::STATUS)?;
    let mut eos = eos_watch(a, &["asterix_ingest"])?;
    let subscribed = [plots.topic().to_string(), adsb.topic().to_string()];
    let subscribed_ref: Vec<&str> = subscribed.iter().map(String::as_str).collect();
    let mut counters = Counters::default();
    let mut assoc = Associator::new(AssociationParams::default());
    let node = a.name.clone();
    // data time reached on each input topic: a track is idle only once both have passed it,
    // so that the skew between the two topics' deliveries does not change where tracks are cut
    let (mut latest_plot, mut latest_adsb) = (f64::NAN, f64::NAN);
    let mut latest = f64::MIN;
    let mut waited = false;
    let mut missing_at_end = 0u64;
    let mut tick = tokio::time::interval(Duration::from_millis(200));
    let mut first_at: Option<std::time::Instant> = None;
    let mut swept_at = f64::MIN;
    let seg_topic = segments.topic().to_string();

    async fn publish_tracks(
        tracks: Vec<Track>,
        p: &crate::associate::SegmentParams,
        common: &Common,
        out: &super::bus::Publisher<Segment>,
        counters: &mut Counters,
        topic: &str,
    ) -> anyhow::Result<()> {
        for t in tracks {
            for s in segment(&t, p) {
                out.publish(convert::segment(&s, common.date_days, &common.plane))
                    .await?;
                counters.sent(topic);
            }
            out.publish(convert::track(&t, common.date_days, &common.plane))
                .await?;
            counters.sent(topic);
        }
        Ok(())
    }

    loop {
        tokio::select! {
            _ = ctx.shutdown.cancelled() => break,
            m = plots.recv() => match m {
                Some(m) => {
                    counters.got(&subscribed[0]);
                    first_at.get_or_insert_with(std::time::Instant::now);
                    let r = from_radar_plot(&m);
                    latest = latest.max(r.t_s);
                    latest_plot = if latest_plot.is_nan() { r.t_s } else { latest_plot.max(r.t_s) };
                    assoc.push(r);
                }
                None => break,
            },
            m = adsb.recv() => match m {
                Some(m) => {
                    counters.got(&subscribed[1]);
                    first_at.get_or_insert_with(std::time::Instant::now);
                    let r = from_adsb_report(&m);
                    latest = latest.max(r.t_s);
                    latest_adsb = if latest_adsb.is_nan() { r.t_s } else { latest_adsb.max(r.t_s) };
                    assoc.push(r);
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
        if let Some(missing) = eos.ready(&counters.received, &subscribed_ref) {
            missing_at_end = missing.values().sum();
            break;
        }
        let watermark = match (latest_plot.is_nan(), latest_adsb.is_nan()) {
            (false, false) => latest_plot.min(latest_adsb),
            (false, true) => latest_plot,
            (true, false) => latest_adsb,
            (true, true) => f64::MIN,
        };
        // sweeping is O(open tracks); once per second of data time is plenty
        if watermark < swept_at + 1.0 {
            continue;
        }
        swept_at = watermark;
        let idle = assoc.take_idle(watermark - timeout_s);
        if !idle.is_empty() {
            if !waited {
                waited = true;
                segments.wait_for_subscribers(want, startup).await;
            }
            publish_tracks(
                idle,
                &seg_params,
                &common,
                &segments,
                &mut counters,
                &seg_topic,
            )
            .await?;
        }
    }
    if !waited {
        let n = segments.wait_for_subscribers(want, startup).await;
        if n < want {
            tracing::warn!("{node}: {n} of {want} subscribers of {seg_topic}; going on");
        }
    }
    let stats = assoc.stats.clone();
    publish_tracks(
        assoc.finish(),
        &seg_params,
        &common,
        &segments,
        &mut counters,
        &seg_topic,
    )
    .await?;
    counters.dropped += missing_at_end + stats.not_finite;
    let received: u64 = counters.received.values().sum();
    let secs = first_at.map_or(0.0, |t| t.elapsed().as_secs_f64());
    let summary = format!(
        "{} reports by address, {} by Mode 3/A, {} unassociated; {} segment messages; {} messages missing; {received} reports received in {secs:.3} s ({:.0} reports/s)",
        stats.by_address,
        stats.by_mode_3a,
        stats.unassociated,
        counters.published.get(&seg_topic).copied().unwrap_or(0),
        missing_at_end,
        if secs > 0.0 {
            received as f64 / secs
        } else {
            0.0
        }
    );
    let linger = Duration::from_secs_f64(a.f64("linger_s")?.unwrap_or(2.0));
    super::runtime::publish_final(
        &ctx.bus,
        &status,
        counters.status(
            &node,
            1.0,
            true,
            summary.clone(),
            common.date_days,
            latest.max(0.0),
        ),
        linger,
    )
    .await?;
    Ok(NodeReport {
        node,
        lost_data: missing_at_end > 0
            || counters.dropped > 0
            || plots.malformed + adsb.malformed + status_in.malformed > 0,
        summary,
    })
}
