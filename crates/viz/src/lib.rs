//! Rerun logging of the node set's topics (feature `rerun`): a map (WGS-84), the system
//! plane, each radar's six bias terms converging (estimate ± σ, per-trajectory estimates,
//! truth), each aircraft's uncompensated latency, reference-trajectory errors against truth,
//! and a per-aircraft table, with the measurement UTC time as the `time` timeline and a
//! default blueprint sent with the recording so that it opens laid out.
//!
//! [`Logger`] is synchronous and owns its [`re_sdk::RecordingStream`]; Rerun's current time is
//! per thread, so the `viz` node feeds one from a single thread through a channel. Point
//! layers (plots, reports, reference points, truth) are buffered per entity and sent as
//! columns (`send_columns`, one row per point), which is what keeps a one-hour scenario's
//! logging to a fraction of a second; a live viewer gets them at least every
//! [`Logger::tick`] interval.
//!
//! Entity paths:
//!
//! | path | what |
//! |---|---|
//! | `world/radar/{sac}_{sic}/plots`, `plane/radar/{sac}_{sic}/plots` | radar plots |
//! | `world/radar/{sac}_{sic}/position` | the radar (static) |
//! | `world/aircraft/{id}/adsb` | ADS-B reports |
//! | `world/aircraft/{id}/reference/{model}` | final reference points, 4-state filter (`nacp` red, `latency` blue) |
//! | `world/aircraft/{id}/reference/{model}_rts` | the same with the RTS smoother |
//! | `world/aircraft/{id}/reference/{model}/track` | the reference as a line (static, latest) |
//! | `world/aircraft/{id}/truth`, `…/truth/track` | truth at 1 Hz and as a line (when given) |
//! | `plane/…` | the same layers in the system plane, km, north up |
//! | `bias/{term}/{sac}_{sic}` (+ `/plus_sigma`, `/minus_sigma`, `/truth`, `/trajectories`) | sensor biases over time |
//! | `latency/{id}` (+ `/truth`) | UL estimates, ms |
//! | `errors/along_track/{model}` (+ `_rts`) | along-track error of reference points against truth, m |
//! | `aircraft` | a Markdown table: address, callsign, UL ± σ, truth |
//! | `tracks` | a Markdown table of the live system tracks (fusion_tracker), every 10 s of data |
//! | `log` | end-of-stream and progress messages of the nodes |
//!
//! `{id}` is the track key in lower case (`3c65a1`, or `a1234_0` for a Mode 3/A track).
//! Rerun's 2D views grow downwards, so the plane layers are logged as (x, −y) to show north
//! up.
//!
//! The code: `error`, `paths` (entity names), `style` (colours, units), `tables` (the
//! Markdown tables), `sinks` (where the recording goes), `writer` (the buffered stream),
//! `blueprint`, `logger` (the [`Logger`], its state, flushing and finishing) and `log` (its
//! calls per message kind, a file each), each using only modules before it in this list;
//! [`node`] is the node that feeds a logger.
#![warn(missing_docs)]
// Numeric code indexes several arrays by the same index; iterator chains would obscure it.
#![allow(clippy::needless_range_loop)]
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used))]

mod blueprint;
mod error;
mod log;
mod logger;
pub mod node;
mod paths;
mod sinks;
mod style;
mod tables;
mod writer;

pub use error::VizError;
pub use logger::{Logger, VizCounts, VizOptions};
pub use paths::entity_id;
pub use sinks::{APP_ID, DEFAULT_VIEWER, DELIVERY_TIMEOUT, Sink, probe_viewer};
pub use writer::TIMELINE;

#[cfg(test)]
mod testing;
#[cfg(test)]
mod tests;
