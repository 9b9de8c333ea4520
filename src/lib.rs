//! survfuse: air-traffic surveillance fusion — ASTERIX ingestion, track association, radar
//! bias estimation, ADS-B uncompensated-latency estimation and reference trajectories.
//!
//! See the README for the tour; each module opens with its own primer.
#![warn(missing_docs)]
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used))]

pub mod asterix;
pub mod geo;
pub mod sensors;
pub mod sim;
pub mod source;
pub mod time;
