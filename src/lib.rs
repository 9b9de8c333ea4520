//! survfuse: air-traffic surveillance fusion — ASTERIX ingestion, track association, radar
//! bias estimation, ADS-B uncompensated-latency estimation and reference trajectories.
//!
//! This crate is the `survfuse` command line and a facade over the workspace's crates, by
//! layer, each usable alone:
//!
//! | crate | what | re-exported here as |
//! |---|---|---|
//! | `survfuse-asterix` | the ASTERIX codec, framings and sources | [`asterix`], [`source`] |
//! | `survfuse-core` | association, estimators, streaming chain, tracker, simulator, evaluation | [`geo`], [`report`], [`stream`], [`estimate`], [`eval`], … |
//! | `survfuse-ros` | ROS 2 messages, CDR, bags, the node set over DDS, launch files | [`ros`], [`bag`], [`nodes`], [`launch`] |
//! | `survfuse-viz` | Rerun logging and the `viz` node (feature `rerun`) | [`viz`] |
#![warn(missing_docs)]

pub use survfuse_asterix as asterix;
pub use survfuse_asterix::source;
pub use survfuse_core::{
    associate, bench, estimate, eval, geo, pipeline, report, results, sensors, sim, stream, time,
    track,
};
pub use survfuse_ros as ros;
pub use survfuse_ros::{bag, launch, node_params, nodes, with_message_type};
#[cfg(feature = "rerun")]
pub use survfuse_viz as viz;

/// Every node this build has: [`nodes::BUILTIN`], and the Rerun `viz` node with the `rerun`
/// feature.
pub fn registry() -> nodes::Registry {
    let r = nodes::Registry::builtin();
    #[cfg(feature = "rerun")]
    let r = r.with(survfuse_viz::node::KIND);
    #[cfg(not(feature = "rerun"))]
    let r = r.without(
        "viz",
        "this survfuse was built without the `rerun` feature (cargo build --features rerun)",
    );
    r
}
