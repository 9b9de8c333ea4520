//! `survfuse bag info BAG`, `survfuse bag dump BAG` and `survfuse bag recover IN OUT`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use super::Outcome;
use survfuse::bag::{self, BagReader};

/// Arguments of `survfuse bag`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub command: BagCommand,
}

/// What to do with a bag.
#[derive(Debug, clap::Subcommand)]
pub enum BagCommand {
    /// Topics, types, message counts and time span of a bag (folder or .mcap).
    Info {
        /// The bag.
        bag: PathBuf,
    },
    /// Print messages as JSON lines: {"topic", "log_time_ns", "publish_time_ns", "message"}.
    Dump {
        /// The bag.
        bag: PathBuf,
        /// Only these topics.
        #[arg(long, num_args = 1..)]
        topics: Vec<String>,
        /// At most this many messages.
        #[arg(long)]
        limit: Option<u64>,
    },
    /// Copy what can be read from a damaged bag (e.g. a recorder killed mid-way) into a
    /// new, complete bag folder.
    Recover {
        /// The damaged bag (folder or .mcap).
        input: PathBuf,
        /// The new bag folder.
        output: PathBuf,
    },
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    match args.command {
        BagCommand::Info { bag } => {
            let r = BagReader::open(&bag)?;
            let mut first = u64::MAX;
            let mut last = 0u64;
            let mut topics = Vec::new();
            let mut counts: Vec<u64> = Vec::new();
            let s = r.read(true, |t, m| {
                if topics.len() < t.len() {
                    topics = t.to_vec();
                }
                if counts.len() <= m.topic {
                    counts.resize(m.topic + 1, 0);
                }
                counts[m.topic] += 1;
                first = first.min(m.log_time_ns);
                last = last.max(m.log_time_ns);
                std::ops::ControlFlow::Continue(())
            })?;
            println!("bag: {}", bag.display());
            for f in &r.files {
                let size = std::fs::metadata(f).map_or(0, |m| m.len());
                println!("file: {} ({:.2} MB)", f.display(), size as f64 / 1e6);
            }
            println!("messages: {}", s.messages);
            if s.messages > 0 {
                println!(
                    "time: {} → {} ({:.3} s)",
                    iso(first),
                    iso(last),
                    (last - first) as f64 / 1e9
                );
            }
            println!("topics:");
            for (t, c) in topics.iter().zip(&counts) {
                println!("  {:<40} {:<40} {c:>9}", t.name, t.type_name);
            }
            if s.skipped_chunks > 0 {
                println!("skipped: {} damaged chunks", s.skipped_chunks);
            }
            let mut outcome = Outcome::Ok;
            if let Some(d) = &s.damaged {
                println!("DAMAGED: {d}");
                outcome = Outcome::LostData;
            }
            if let Some(m) = &r.metadata_counts {
                // topics metadata.yaml names that the files do not have count too
                let in_file: BTreeMap<&str, u64> = topics
                    .iter()
                    .zip(&counts)
                    .map(|(t, c)| (t.name.as_str(), *c))
                    .collect();
                let names: std::collections::BTreeSet<&str> = in_file
                    .keys()
                    .copied()
                    .chain(m.keys().map(String::as_str))
                    .collect();
                for name in names {
                    let (said, has) = (
                        m.get(name).copied().unwrap_or(0),
                        in_file.get(name).copied().unwrap_or(0),
                    );
                    if said != has {
                        println!(
                            "metadata.yaml says {said} messages on {name}, the files have {has}"
                        );
                        if has < said {
                            outcome = Outcome::LostData;
                        }
                    }
                }
            }
            Ok(outcome)
        }
        BagCommand::Dump { bag, topics, limit } => {
            use std::io::Write as _;
            let r = BagReader::open(&bag)?;
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::new(stdout.lock());
            let mut n = 0u64;
            let mut undecodable = 0u64;
            let mut io_error = None;
            let s = r.read(true, |t, m| {
                let topic = &t[m.topic];
                if !topics.is_empty() && !topics.contains(&topic.name) {
                    return std::ops::ControlFlow::Continue(());
                }
                let value = survfuse::with_message_type!(&topic.type_name, T => {
                    survfuse::ros::cdr::decode::<T>(&m.data)
                        .ok()
                        .and_then(|v| serde_json::to_value(v).ok())
                }, else => None);
                let Some(value) = value else {
                    undecodable += 1;
                    return std::ops::ControlFlow::Continue(());
                };
                let line = serde_json::json!({
                    "topic": topic.name,
                    "log_time_ns": m.log_time_ns,
                    "publish_time_ns": m.publish_time_ns,
                    "message": value,
                });
                if let Err(e) = writeln!(out, "{line}") {
                    io_error = Some(e);
                    return std::ops::ControlFlow::Break(());
                }
                n += 1;
                if limit.is_some_and(|l| n >= l) {
                    return std::ops::ControlFlow::Break(());
                }
                std::ops::ControlFlow::Continue(())
            })?;
            out.flush()?;
            if let Some(e) = io_error
                && e.kind() != std::io::ErrorKind::BrokenPipe
            {
                return Err(e.into());
            }
            if undecodable > 0 {
                eprintln!("{undecodable} messages of types survfuse does not know were skipped");
            }
            if let Some(d) = &s.damaged {
                eprintln!("DAMAGED: {d}");
                return Ok(Outcome::LostData);
            }
            Ok(Outcome::Ok)
        }
        BagCommand::Recover { input, output } => {
            let (summary, read) = bag::recover(&input, &output)?;
            let n: u64 = summary.counts.values().sum();
            match &read.damaged {
                Some(d) => eprintln!(
                    "recovered {n} messages; {} damaged chunks skipped; first damage: {d}",
                    read.skipped_chunks
                ),
                None => eprintln!("{} was intact: copied {n} messages", input.display()),
            }
            println!("{}", summary.dir.display());
            Ok(Outcome::Ok)
        }
    }
}

fn iso(ns: u64) -> String {
    let s = ns / 1_000_000_000;
    let (y, m, d) = survfuse::time::civil_from_days((s / 86_400) as i64);
    let t = s % 86_400;
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}.{:03}Z",
        t / 3600,
        t / 60 % 60,
        t % 60,
        ns % 1_000_000_000 / 1_000_000
    )
}
