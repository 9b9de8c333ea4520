//! The node set: thin adapters over the core, written once against [`bus::Bus`], so that
//! the same code runs as separate processes over DDS or together in one process.
//!
//! | node | in | out |
//! |---|---|---|
//! | `asterix_ingest` | a file, pcap, UDP, or `/asterix/packets` | `/surveillance/radar/plots`, `/surveillance/adsb/reports` |
//! | `track_association` | plots, ADS-B reports | `/surveillance/segments` (sections and track pieces, numbered) |
//! | `radar_bias_estimator` | segments | `/surveillance/radar/trajectory_bias`, `/surveillance/radar/bias` (latched, versioned) |
//! | `adsb_latency_corrector` | segments, biases, plots, ADS-B reports | `/surveillance/adsb/latency`, `/surveillance/reference`, `/surveillance/radar/plots_corrected`, `/surveillance/adsb/reports_corrected` |
//! | `fusion_tracker` | corrected plots and ADS-B reports | `/surveillance/tracks` (SystemTrack), ASTERIX CAT062 (file, UDP) |
//!
//! | `recorder` | any survfuse topics | a rosbag2 MCAP bag |
//! | `replay` | a bag | its recorded topics |
//! | `viz` | plots, reports, biases, UL, references, status | Rerun (.rrd file or a viewer) |
//! | `standard_outputs` | corrected ADS-B reports, references, system tracks | `/surveillance/markers` (MarkerArray), `/surveillance/adsb/fix` (NavSatFix), `/surveillance/traffic` (ADSBVehicle fields) |
//!
//! Every node publishes its progress and end of stream on `/surveillance/status`. Each node is
//! written once against [`runner::Node`]; [`runner::run`] owns the lifecycle. [`BUILTIN`] is
//! the table of this crate's nodes; a [`Registry`] adds those of crates above this one (the
//! Rerun `viz` node of `survfuse-viz`), and is what the launcher and `survfuse node` look
//! executables up in.

pub mod association;
pub mod bus;
pub mod common;
pub mod counters;
pub mod flow;
pub mod ingest;
pub mod latency;
pub mod outputs;
pub mod params;
pub mod radar_bias;
pub mod recorder;
pub mod replay;
pub mod runner;
pub mod runtime;
pub mod tracker;

use std::future::Future;
use std::pin::Pin;

use runtime::{NodeContext, NodeReport};

/// A node's run, boxed so that kinds of node sit in one table.
pub type NodeRun = Pin<Box<dyn Future<Output = anyhow::Result<NodeReport>> + Send>>;

/// A kind of node: its executable name, and what the launcher, `survfuse node` and the tools
/// that go through every node's parameters need of it.
#[derive(Clone, Copy)]
pub struct NodeKind {
    /// The executable name ([`runner::Node::EXEC`]).
    pub exec: &'static str,
    /// One line: what it does ([`runner::Node::ABOUT`]).
    pub about: &'static str,
    /// One of the processing chain, whose ends of stream end a run (the others record,
    /// replay, show or re-publish).
    pub processing: bool,
    run: fn(NodeContext) -> NodeRun,
    help: fn() -> String,
    params: fn() -> Vec<params::ParamDoc>,
}

fn run_boxed<N: runner::Node>(ctx: NodeContext) -> NodeRun {
    Box::pin(runner::run::<N>(ctx))
}

fn params_of<N: runner::Node>() -> Vec<params::ParamDoc> {
    use params::Params;
    let mut d = N::Params::docs();
    d.extend(common::CommonParams::docs());
    d
}

impl NodeKind {
    /// The kind of the node type `N`.
    pub const fn of<N: runner::Node>(processing: bool) -> Self {
        NodeKind {
            exec: N::EXEC,
            about: N::ABOUT,
            processing,
            run: run_boxed::<N>,
            help: runner::help::<N>,
            params: params_of::<N>,
        }
    }

    /// Runs one node of this kind in `ctx`, to its end.
    pub fn run(&self, ctx: NodeContext) -> NodeRun {
        (self.run)(ctx)
    }

    /// Its parameter help.
    pub fn help(&self) -> String {
        (self.help)()
    }

    /// Its parameters, then those every node has.
    pub fn param_docs(&self) -> Vec<params::ParamDoc> {
        (self.params)()
    }
}

impl std::fmt::Debug for NodeKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NodeKind")
            .field("exec", &self.exec)
            .field("processing", &self.processing)
            .finish()
    }
}

/// This crate's nodes, in the order of the data flow.
pub const BUILTIN: &[NodeKind] = &[
    NodeKind::of::<ingest::Ingest>(true),
    NodeKind::of::<association::Association>(true),
    NodeKind::of::<radar_bias::RadarBias>(true),
    NodeKind::of::<latency::Corrector>(true),
    NodeKind::of::<tracker::FusionTracker>(true),
    NodeKind::of::<recorder::Recorder>(false),
    NodeKind::of::<replay::Replay>(false),
    NodeKind::of::<outputs::StandardOutputs>(false),
];

/// A set of node kinds keyed on their executable names.
#[derive(Debug, Clone, Default)]
pub struct Registry {
    kinds: Vec<NodeKind>,
    absent: Vec<(&'static str, &'static str)>,
}

/// An executable name the registry does not have.
#[derive(Debug, Clone, thiserror::Error)]
#[error("unknown node '{exec}' (nodes: {known}){why}")]
pub struct UnknownNode {
    /// The name asked for.
    pub exec: String,
    /// The names there are, comma-separated.
    pub known: String,
    /// Why a known kind is not in this build, if it is one.
    pub why: String,
}

impl Registry {
    /// [`BUILTIN`].
    pub fn builtin() -> Self {
        Registry {
            kinds: BUILTIN.to_vec(),
            absent: Vec::new(),
        }
    }

    /// With `kind` too (in place of one of the same name).
    pub fn with(mut self, kind: NodeKind) -> Self {
        self.kinds.retain(|k| k.exec != kind.exec);
        self.kinds.push(kind);
        self
    }

    /// With `exec` named as a node this build lacks, and why (a feature left out).
    pub fn without(mut self, exec: &'static str, why: &'static str) -> Self {
        self.absent.push((exec, why));
        self
    }

    /// The kind named `exec`.
    pub fn get(&self, exec: &str) -> Result<&NodeKind, UnknownNode> {
        self.kinds
            .iter()
            .find(|k| k.exec == exec)
            .ok_or_else(|| UnknownNode {
                exec: exec.to_string(),
                known: self.execs().join(", "),
                why: self
                    .absent
                    .iter()
                    .find(|(e, _)| *e == exec)
                    .map(|(_, why)| format!(": {why}"))
                    .unwrap_or_default(),
            })
    }

    /// Every kind, processing nodes first.
    pub fn kinds(&self) -> impl Iterator<Item = &NodeKind> {
        let (a, b): (Vec<_>, Vec<_>) = self.kinds.iter().partition(|k| k.processing);
        a.into_iter().chain(b)
    }

    /// The executable names, processing nodes first.
    pub fn execs(&self) -> Vec<&'static str> {
        self.kinds().map(|k| k.exec).collect()
    }

    /// The processing nodes' names.
    pub fn processing(&self) -> Vec<&'static str> {
        self.kinds()
            .filter(|k| k.processing)
            .map(|k| k.exec)
            .collect()
    }
}
