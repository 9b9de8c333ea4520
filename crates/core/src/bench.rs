//! Throughput figures of the offline code, for `survfuse bench`: typed decode of a feed in
//! memory, and the whole chain on it (reports, association, segmentation, biases, ULs,
//! references). Each figure says its work, the time one pass took (the mean over passes
//! repeated for at least a given time) and the rate. The criterion benches measure the same
//! kernels with statistics; these are what a user's machine does, end to end.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::pipeline::{self, AdsbParams, ChainParams};
use crate::report::ReportOptions;
use survfuse_asterix::Decoder;

/// One figure: a row of the bench's table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Figure {
    /// What is measured.
    pub figure: String,
    /// The work of one pass.
    pub work: String,
    /// One pass, s.
    pub seconds: f64,
    /// The rate, in its unit (`records/s` …), with anything else worth a look.
    pub rate: String,
    /// The figure's number, for machines: in [`Figure::unit`] (None when it has none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// The unit of [`Figure::value`]: `records/s`, `reports/s`, `ms (p50)`, …
    #[serde(skip_serializing_if = "String::is_empty")]
    pub unit: String,
}

/// This machine: cores and CPU model.
pub fn machine() -> String {
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    format!("{cores} cores, {model}")
}

/// A rate in `unit`s per second, with k or M.
pub fn si(rate: f64, unit: &str) -> String {
    if rate >= 1e6 {
        format!("{:.2} M {unit}/s", rate / 1e6)
    } else if rate >= 1e3 {
        format!("{:.1} k {unit}/s", rate / 1e3)
    } else {
        format!("{rate:.0} {unit}/s")
    }
}

/// Repeats `f` for at least `min_s` (at least once); returns runs and total time.
pub fn repeat(min_s: f64, mut f: impl FnMut()) -> (u32, f64) {
    let t0 = Instant::now();
    let mut n = 0;
    while n == 0 || t0.elapsed().as_secs_f64() < min_s {
        f();
        n += 1;
    }
    (n, t0.elapsed().as_secs_f64())
}

/// Typed decode of every record of `datagrams`, in memory, repeated for at least `min_s`.
pub fn decode(datagrams: &[&[u8]], min_s: f64) -> Figure {
    let bytes: u64 = datagrams.iter().map(|d| d.len() as u64).sum();
    let mut records = 0u64;
    let mut sum = 0u64;
    let (n, secs) = repeat(min_s, || {
        let mut d = Decoder::default();
        for dg in datagrams {
            d.decode(dg, 0, |r| sum += u64::from(r.record.category()), |_| {});
        }
        records = d.stats.records_total();
    });
    std::hint::black_box(sum);
    let per = secs / f64::from(n);
    Figure {
        figure: "decode (typed, in memory)".into(),
        work: format!("{records} records, {:.1} MB, ×{n}", bytes as f64 / 1e6),
        seconds: per,
        rate: format!(
            "{} ({:.0} MB/s)",
            si(records as f64 / per, "records"),
            bytes as f64 / per / 1e6
        ),
        value: Some(records as f64 / per),
        unit: "records/s".into(),
    }
}

/// The offline chain on `datagrams` (decode → references), repeated for at least `min_s`.
pub fn chain(datagrams: &[&[u8]], options: &ReportOptions, min_s: f64) -> Figure {
    let mut n_reports = 0usize;
    let mut n_refs = 0usize;
    let (n, secs) = repeat(min_s, || {
        let reps = pipeline::reports(datagrams.iter().copied(), options.clone());
        let res = pipeline::full(
            &reps.reports,
            &ChainParams::default(),
            &AdsbParams::default(),
        );
        n_reports = reps.reports.len();
        n_refs = res.references.len();
    });
    let per = secs / f64::from(n);
    Figure {
        figure: "offline chain (decode → references)".into(),
        work: format!("{n_reports} reports, {n_refs} references, ×{n}"),
        seconds: per,
        rate: si(n_reports as f64 / per, "reports"),
        value: Some(n_reports as f64 / per),
        unit: "reports/s".into(),
    }
}
