//! `survfuse decode`: ASTERIX to JSON lines (one object per record) or a summary.

use std::io::Write;
use std::ops::ControlFlow;
use std::path::PathBuf;

use anyhow::Context;

use super::Outcome;
use survfuse::asterix::json::{Place, write_line};
use survfuse::asterix::{DecodeError, Decoder};
use survfuse::source::{self, Framing, SourceOptions, SourceStats};

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// One JSON object per record on stdout.
    Jsonl,
    /// Only the summary (on stdout).
    Summary,
}

/// Arguments of `survfuse decode`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input: a file (plain ASTERIX blocks, pcap, pcapng, FINAL, GPS or ORADIS, detected
    /// from its content) or
    /// `udp://[ADDR]:PORT[?iface=NAME][&allow=NETS][&source=SENDER]` (ADDR defaults to
    /// 127.0.0.1; a multicast group is joined on the named interface; `allow=` takes only
    /// these senders, e.g. `10.1.0.0/16,192.0.2.7`; `source=` joins a group for one sender).
    pub input: String,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Jsonl)]
    pub format: Format,
    /// Decode only these categories (repeatable); other blocks are skipped and counted.
    #[arg(long = "category", value_name = "N")]
    pub categories: Vec<u8>,
    /// pcap: keep only UDP datagrams to this destination port.
    #[arg(long)]
    pub port: Option<u16>,
    /// How the input is framed: detected from the content by default (plain blocks, pcap,
    /// FINAL, GPS, ORADIS; per datagram for UDP payloads), or forced. On a capture or live
    /// UDP, `oradis` reads ORADIS frames inside every payload.
    #[arg(long, default_value_t = Framing::Auto, value_parser = super::input::framing_parser())]
    pub framing: Framing,
    /// Edition of a category, for every source or one: `21=0.26`, `21@20/5=0.26`,
    /// `21=auto` (repeatable; default auto: per source, the edition under which its first
    /// block reads as reports, named in the summary).
    #[arg(long = "edition", value_name = "CAT[@SAC/SIC]=EDITION")]
    pub editions: Vec<String>,
    /// UDP: stop after this many seconds without data.
    #[arg(long, value_name = "S")]
    pub idle_timeout: Option<f64>,
    /// UDP: stop after this many datagrams.
    #[arg(long, value_name = "N")]
    pub count: Option<u64>,
    /// Write the JSON lines here instead of stdout.
    #[arg(long, short)]
    pub output: Option<PathBuf>,
}

/// Errors listed verbatim in the summary.
const MAX_LISTED_ERRORS: usize = 20;

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let options = SourceOptions {
        port: args.port,
        idle_timeout_s: args.idle_timeout,
        framing: args.framing,
        allow_from: Vec::new(),
    };
    let mut src = source::open(&args.input, &options)?;
    let name = src.name().to_string();
    let bar = super::progress_bar(src.size_hint().unwrap_or(0), 4 << 20, "decoding");
    // lines are appended to a plain buffer, written out a megabyte at a time
    let mut sink: Box<dyn Write> = match (&args.output, args.format) {
        (_, Format::Summary) => Box::new(std::io::sink()),
        (Some(p), _) => {
            Box::new(std::fs::File::create(p).with_context(|| format!("creating {}", p.display()))?)
        }
        (None, _) => Box::new(std::io::stdout().lock()),
    };
    // a live feed's lines go out with each datagram, as they arrive
    let live = args.input.starts_with("udp://");
    const CHUNK: usize = 1 << 20;
    let mut out: Vec<u8> = Vec::with_capacity(2 * CHUNK);
    let mut decoder = Decoder::with_categories(args.categories.clone());
    decoder.editions = survfuse::asterix::Editions::parse(args.editions.iter().map(|s| s.as_str()))
        .map_err(|e| anyhow::anyhow!("--edition {e}"))?;
    let mut errors: Vec<String> = Vec::new();
    let mut write_error: Option<std::io::Error> = None;
    let mut seen = 0u64;
    let mut last_shown = 0u64;
    let stats = src.run(&mut |d| {
        if d.payload.is_empty() {
            return ControlFlow::Continue(());
        }
        let base = d.file_offset.unwrap_or(0) as usize;
        let (index, time_s, tod_s, source_addr) = (
            d.index,
            d.receive_time_s,
            d.recorded_time_of_day_s,
            d.source,
        );
        decoder.decode(
            d.payload,
            base,
            |rec| {
                if write_error.is_some() || args.format == Format::Summary {
                    return;
                }
                let place = Place {
                    datagram: index,
                    offset: rec.offset as u64,
                    receive_time_s: time_s,
                    recorded_time_of_day_s: tod_s,
                    source: source_addr,
                };
                if let Err(e) = write_line(&mut out, &place, rec.record) {
                    write_error = Some(e.into());
                }
            },
            |e: DecodeError| {
                if errors.len() < MAX_LISTED_ERRORS {
                    errors.push(format!("{name}: datagram {index}: {e}"));
                }
            },
        );
        seen += 1;
        // out after each datagram once a mebibyte has gathered (a datagram adds at most
        // about one more), or every time for a live feed
        if (live || out.len() >= CHUNK) && !out.is_empty() && write_error.is_none() {
            let written = sink.write_all(&out);
            if let Err(e) = if live {
                written.and_then(|()| sink.flush())
            } else {
                written
            } {
                write_error = Some(e);
            }
            out.clear();
        }
        // the bar moves a mebibyte at a time (a clock read and a lock per datagram was 5 %
        // of a summary decode), as input.rs does
        if let Some(off) = d.file_offset
            && off >= last_shown + (1 << 20)
        {
            last_shown = off;
            bar.set_position(off + d.payload.len() as u64);
        }
        if write_error.is_some() || args.count.is_some_and(|c| seen >= c) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })?;
    bar.finish_and_clear();
    if let Some(e) = write_error
        && e.kind() != std::io::ErrorKind::BrokenPipe
    {
        return Err(e).context("writing output");
    }
    sink.write_all(&out)
        .and_then(|()| sink.flush())
        .or_else(|e| {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                Ok(())
            } else {
                Err(e)
            }
        })?;
    drop(sink);

    let verdict = verdict(&decoder, &stats, args.categories.is_empty());
    let mut summary = summary_text(&name, &decoder, &stats, &errors);
    if let Some(why) = &verdict {
        summary.push_str(&format!("  not fully read: {why}\n"));
    }
    if args.format == Format::Summary {
        print!("{summary}");
    } else {
        eprint!("{summary}");
    }
    Ok(if verdict.is_some() {
        Outcome::LostData
    } else {
        Outcome::Ok
    })
}

/// Why the input was not fully read (exit status 3), if it was not: nothing decoded, bytes
/// skipped, decode errors, or a framing that had to be detected and was not recognised.
fn verdict(decoder: &Decoder, src: &SourceStats, unfiltered: bool) -> Option<String> {
    let s = &decoder.stats;
    let mut why = Vec::new();
    if src.framing_unknown {
        why.push("the framing is unknown (see above; --framing chooses one)".to_string());
    }
    if s.records_total() == 0 && unfiltered {
        why.push(if s.blocks == 0 {
            "no data block found".to_string()
        } else {
            "no record of a category survfuse decodes".to_string()
        });
    }
    if src.skipped_bytes > 0 {
        why.push(format!("{} input bytes skipped", src.skipped_bytes));
    }
    if s.errors_total() > 0 {
        why.push(format!("{} decode errors", s.errors_total()));
    }
    if src.lost_data() && src.skipped_bytes == 0 {
        why.push("packets or datagrams skipped".to_string());
    }
    (!why.is_empty()).then(|| why.join("; "))
}

fn summary_text(name: &str, decoder: &Decoder, src: &SourceStats, errors: &[String]) -> String {
    use std::fmt::Write as _;
    let s = &decoder.stats;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{name}: {} datagrams, {} bytes, {} data blocks",
        src.datagrams, src.bytes, s.blocks
    );
    if !src.framing.is_empty() {
        let _ = writeln!(t, "  framing: {}", src.framing);
    }
    if !src.payload_framings.is_empty() {
        let list: Vec<String> = src
            .payload_framings
            .iter()
            .map(|(k, n)| format!("{n} {k}"))
            .collect();
        let _ = writeln!(t, "  datagrams: {}", list.join(", "));
    }
    for (cat, n) in s.records_by_category() {
        let _ = writeln!(t, "  CAT{cat:03}: {n} records");
    }
    for (id, ed) in &decoder.editions.chosen {
        if *ed != survfuse::asterix::Cat021Edition::V2 {
            let _ = writeln!(
                t,
                "  CAT021 from {id}: edition {} (auto: its blocks read as reports only under it; --edition 21@{id}=2.6 overrides)",
                ed.name()
            );
        }
    }
    for (cat, n) in s.unknown_by_category() {
        let _ = writeln!(
            t,
            "  CAT{cat:03}: {n} blocks skipped (category not decoded)"
        );
    }
    if s.filtered_blocks > 0 {
        let _ = writeln!(t, "  {} blocks skipped by --category", s.filtered_blocks);
    }
    if s.errors_total() > 0 {
        let _ = writeln!(
            t,
            "  {} decode errors, rest of block skipped each time:",
            s.errors_total()
        );
        for (kind, n) in &s.errors {
            let _ = writeln!(t, "    {kind}: {n}");
        }
        for e in errors {
            let _ = writeln!(t, "    {e}");
        }
        if (s.errors_total() as usize) > errors.len() {
            let _ = writeln!(t, "    … {} more", s.errors_total() as usize - errors.len());
        }
    }
    if src.issue_count > 0 || !src.skipped.is_empty() {
        let _ = writeln!(t, "  input: {} bytes skipped", src.skipped_bytes);
        for (kind, n) in &src.skipped {
            let _ = writeln!(t, "    {kind}: {n}");
        }
        for i in &src.issues {
            let _ = writeln!(t, "    {}", i.message);
        }
    }
    t
}
