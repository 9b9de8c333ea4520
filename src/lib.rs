//! survfuse: air-traffic surveillance fusion — ASTERIX ingestion, track association, radar
//! bias estimation, ADS-B uncompensated-latency estimation and reference trajectories.
//!
//! See the README for the tour; each module opens with its own primer.
#![warn(missing_docs)]
// Numeric code indexes several arrays by the same index; iterator chains would obscure it.
#![allow(clippy::needless_range_loop)]
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used))]

pub mod associate;
pub mod asterix;
pub mod bag;
pub mod estimate;
pub mod eval;
pub mod geo;
pub mod launch;
pub mod nodes;
pub mod pipeline;
pub mod report;
pub mod ros;
pub mod sensors;
pub mod sim;
pub mod source;
pub mod stream;
pub mod time;
pub mod track;
#[cfg(feature = "rerun")]
pub mod viz;
