//! The core of survfuse: geodesy, sensor-neutral reports, association and segmentation,
//! the estimators (radar noise and biases, ADS-B error models, uncompensated latency,
//! reference trajectories), the streaming chain, the system tracker, the simulator with
//! ground truth, and the evaluation against it.
//!
//! Synchronous and free of transport: no tokio, DDS or Rerun. The nodes of `survfuse-ros` and
//! the offline commands of the `survfuse` binary are thin adapters over it.
#![warn(missing_docs)]
// Numeric code indexes several arrays by the same index; iterator chains would obscure it.
#![allow(clippy::needless_range_loop)]
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used))]

pub mod associate;
pub mod bench;
pub mod estimate;
pub mod eval;
pub mod geo;
pub mod pipeline;
pub mod report;
pub mod results;
pub mod sensors;
pub mod sim;
pub mod stream;
pub mod time;
pub mod track;
