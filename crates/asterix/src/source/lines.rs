//! Redundant lines: several sources read as one, each datagram tagged with its line
//! ([`DatagramRef::line`]).
//!
//! Files are merged in time order: each line is read on its own thread (its datagrams keep
//! their order) and the merge always hands on the earliest head, so two recordings of one
//! feed on two lines come out interleaved as they were received. A datagram's time is its
//! receive time (pcap, pcapng), else the time of day its recording framing stamped it with
//! (FINAL, GPS), else the time of day of its first record that has one (raw blocks); as a
//! time of day, unwrapped across midnight per line, so lines of different framings compare.
//! Live inputs (UDP) are taken as they arrive, whatever their line.
//!
//! Passing each record once is the decoder's side ([`crate::redundancy::Redundancy`]); this
//! module only brings the lines together.

use std::collections::{HashMap, VecDeque};
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

use super::{DatagramRef, DatagramSource, SourceError, SourceStats};

/// Datagrams sent from a line's thread in one message (fewer wake-ups).
const BATCH: usize = 256;
/// Batches queued per line, at most (memory stays bounded whatever the lines' lengths).
const QUEUED: usize = 8;

/// Several sources read as one (see the module doc).
pub struct Lines {
    lines: Vec<Box<dyn DatagramSource>>,
    name: String,
    stats: Vec<SourceStats>,
}

impl Lines {
    /// The lines, in order: line 0 is the first (`A`), line 1 the second (`B`), …
    pub fn new(lines: Vec<Box<dyn DatagramSource>>) -> Self {
        let name = lines
            .iter()
            .map(|l| l.name().to_string())
            .collect::<Vec<_>>()
            .join(" + ");
        Lines {
            lines,
            name,
            stats: Vec::new(),
        }
    }

    /// Each line's own counters after [`DatagramSource::run`].
    pub fn line_stats(&self) -> &[SourceStats] {
        &self.stats
    }

    /// The one source itself, or several read as lines.
    pub fn or_single(mut sources: Vec<Box<dyn DatagramSource>>) -> Box<dyn DatagramSource> {
        if sources.len() == 1 {
            sources.remove(0)
        } else {
            Box::new(Lines::new(sources))
        }
    }
}

/// The letter naming line `i` in summaries: A, B, …, then numbers.
pub fn line_name(i: usize) -> String {
    match u8::try_from(i) {
        Ok(n) if n < 26 => char::from(b'A' + n).to_string(),
        _ => format!("{}", i + 1),
    }
}

/// A datagram taken off its line's thread.
struct Owned {
    index: u64,
    file_offset: Option<u64>,
    receive_time_s: Option<f64>,
    recorded_time_of_day_s: Option<f64>,
    source: Option<std::net::SocketAddr>,
    destination: Option<std::net::SocketAddr>,
    payload: Vec<u8>,
    /// Merge time, µs (see the module doc).
    key: i64,
    /// Of the payload, to recognise a copy on another line.
    hash: u64,
}

impl Owned {
    fn as_ref(&self, line: usize) -> DatagramRef<'_> {
        DatagramRef {
            line,
            index: self.index,
            file_offset: self.file_offset,
            receive_time_s: self.receive_time_s,
            recorded_time_of_day_s: self.recorded_time_of_day_s,
            source: self.source,
            destination: self.destination,
            payload: &self.payload,
        }
    }
}

/// A line's merge clock: time of day, unwrapped across midnight.
#[derive(Default)]
struct Clock {
    last: f64,
    day: f64,
    started: bool,
}

impl Clock {
    fn key(&mut self, d: &DatagramRef<'_>) -> f64 {
        let tod = d
            .receive_time_s
            .map(|t| t.rem_euclid(crate::DAY_S))
            .or(d.recorded_time_of_day_s)
            .or_else(|| crate::first_time_of_day(d.payload));
        let Some(tod) = tod.filter(|t| t.is_finite()) else {
            return self.last;
        };
        let mut t = tod + self.day;
        if self.started && t < self.last - crate::DAY_S / 2.0 {
            self.day += crate::DAY_S;
            t += crate::DAY_S;
        }
        self.started = true;
        self.last = t;
        t
    }
}

/// An owned copy of `d`; with the line's merge `clock`, its merge time and payload hash
/// too (a live line is taken as it comes and needs neither).
fn own(d: DatagramRef<'_>, clock: Option<&mut Clock>) -> Owned {
    let (key, hash) = match clock {
        Some(c) => (c.key(&d), payload_hash(d.payload)),
        None => (0.0, 0),
    };
    Owned {
        index: d.index,
        file_offset: d.file_offset,
        receive_time_s: d.receive_time_s,
        recorded_time_of_day_s: d.recorded_time_of_day_s,
        source: d.source,
        destination: d.destination,
        payload: d.payload.to_vec(),
        key: (key * 1e6).round() as i64,
        hash,
    }
}

/// What a line's thread sends.
enum Sent {
    Batch(Vec<Owned>),
    Live(usize, Owned),
}

impl DatagramSource for Lines {
    fn name(&self) -> &str {
        &self.name
    }

    fn size_hint(&self) -> Option<u64> {
        self.lines.iter().map(|l| l.size_hint()).sum()
    }

    fn is_live(&self) -> bool {
        self.lines.iter().any(|l| l.is_live())
    }

    fn run(
        &mut self,
        f: &mut dyn FnMut(DatagramRef<'_>) -> ControlFlow<()>,
    ) -> Result<SourceStats, SourceError> {
        let live = self.is_live();
        let stop = AtomicBool::new(false);
        let n = self.lines.len();
        let results = std::thread::scope(|scope| {
            let mut rxs = Vec::with_capacity(n);
            let (live_tx, live_rx) = mpsc::sync_channel::<Sent>(QUEUED * BATCH);
            let mut handles = Vec::with_capacity(n);
            for (i, line) in self.lines.iter_mut().enumerate() {
                let (tx, rx) = if live {
                    (live_tx.clone(), None)
                } else {
                    let (tx, rx) = mpsc::sync_channel::<Sent>(QUEUED);
                    (tx, Some(rx))
                };
                rxs.push(rx);
                let stop = &stop;
                handles.push(scope.spawn(move || read_line(i, line.as_mut(), live, &tx, stop)));
            }
            drop(live_tx);
            if live {
                take_live(&live_rx, &stop, f);
            } else {
                merge(rxs, &stop, f);
            }
            stop.store(true, Ordering::Relaxed);
            drop(live_rx);
            handles
                .into_iter()
                .map(|h| {
                    h.join().unwrap_or_else(|_| {
                        Err(SourceError::BadSpec {
                            input: "a line".into(),
                            reason: "its reader stopped unexpectedly".into(),
                        })
                    })
                })
                .collect::<Vec<_>>()
        });
        let mut all = SourceStats::default();
        self.stats.clear();
        for (i, r) in results.into_iter().enumerate() {
            let s = r?;
            all.datagrams += s.datagrams;
            all.bytes += s.bytes;
            all.skipped_bytes += s.skipped_bytes;
            for (k, v) in &s.skipped {
                *all.skipped.entry(k).or_default() += v;
            }
            for (k, v) in &s.payload_framings {
                *all.payload_framings.entry(k).or_default() += v;
            }
            all.issue_count += s.issue_count;
            for issue in &s.issues {
                if all.issues.len() < SourceStats::MAX_ISSUES {
                    all.issues.push(issue.clone());
                }
            }
            all.framing_unknown |= s.framing_unknown;
            if !all.framing.is_empty() {
                all.framing.push_str("; ");
            }
            all.framing
                .push_str(&format!("line {}: {}", line_name(i), s.framing));
            self.stats.push(s);
        }
        Ok(all)
    }
}

/// Reads one line to its end (or until the merge stops), sending its datagrams.
fn read_line(
    i: usize,
    line: &mut dyn DatagramSource,
    live: bool,
    tx: &mpsc::SyncSender<Sent>,
    stop: &AtomicBool,
) -> Result<SourceStats, SourceError> {
    let mut clock = Clock::default();
    let mut batch = Vec::with_capacity(BATCH);
    let r = line.run(&mut |d| {
        if stop.load(Ordering::Relaxed) {
            return ControlFlow::Break(());
        }
        if live {
            return match tx.send(Sent::Live(i, own(d, None))) {
                Ok(()) => ControlFlow::Continue(()),
                Err(_) => ControlFlow::Break(()),
            };
        }
        batch.push(own(d, Some(&mut clock)));
        if batch.len() == BATCH {
            let full = std::mem::replace(&mut batch, Vec::with_capacity(BATCH));
            if tx.send(Sent::Batch(full)).is_err() {
                return ControlFlow::Break(());
            }
        }
        ControlFlow::Continue(())
    });
    if !batch.is_empty() {
        let _ = tx.send(Sent::Batch(batch));
    }
    r
}

/// Hands on live datagrams as they come.
fn take_live(
    rx: &mpsc::Receiver<Sent>,
    stop: &AtomicBool,
    f: &mut dyn FnMut(DatagramRef<'_>) -> ControlFlow<()>,
) {
    while let Ok(sent) = rx.recv() {
        if let Sent::Live(i, d) = sent
            && f(d.as_ref(i)).is_break()
        {
            stop.store(true, Ordering::Relaxed);
            return;
        }
    }
}

/// How much of each line the merge reads before it hands anything on, to learn the lines'
/// delays from the datagrams they have in common, µs of merge time.
const ALIGN_US: i64 = 2_000_000;
/// … or at most this many datagrams of a line (a line without times would be read whole).
const ALIGN_MAX: usize = 20_000;
/// Copies remembered for learning the delays, µs of merge time.
const REMEMBER_US: i64 = 10_000_000;
/// Delay samples a line's delay is the least of.
const SAMPLES: usize = 1023;
/// Taken off a line's delay, µs: both lines' times are rounded (a capture's to the
/// microsecond), so that a copy whose delay is a rounding step shorter than the least seen
/// so far still comes after line A's.
const GUARD_US: i64 = 10;

/// Each line's delay behind line A, learned from the datagrams both delivered: the least
/// of the last [`SAMPLES`] differences of their merge times. The least, so that a line whose
/// delay varies never brings a datagram ahead of line A's copy of it: what the lines share
/// comes in line A's order, and only what line A lacks can come a little late.
struct Delays {
    samples: Vec<VecDeque<i64>>,
    /// Per line, µs (line 0: 0).
    us: Vec<i64>,
    fresh: Vec<usize>,
}

impl Delays {
    fn new(n: usize) -> Self {
        Delays {
            samples: vec![VecDeque::new(); n],
            us: vec![0; n],
            fresh: vec![0; n],
        }
    }

    fn sample(&mut self, line: usize, delay_us: i64) {
        debug_assert!(line > 0);
        let s = &mut self.samples[line];
        if s.len() == SAMPLES {
            s.pop_front();
        }
        s.push_back(delay_us);
        self.fresh[line] += 1;
        // the least again after every few samples, and at once for the first ones
        if self.fresh[line] >= 16 || s.len() < 16 {
            self.fresh[line] = 0;
            self.us[line] = s.iter().copied().min().unwrap_or(0) - GUARD_US;
        }
    }
}

fn payload_hash(p: &[u8]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    p.hash(&mut h);
    h.finish()
}

/// Merges the lines' datagrams by time: the earliest head first (its merge time less its
/// line's delay behind line A), the lower line on a tie. A line that lags the others is so
/// read as if it had not: what only it delivered comes where line A would have had it.
fn merge(
    rxs: Vec<Option<mpsc::Receiver<Sent>>>,
    stop: &AtomicBool,
    f: &mut dyn FnMut(DatagramRef<'_>) -> ControlFlow<()>,
) {
    let n = rxs.len();
    let mut heads: Vec<VecDeque<Owned>> = (0..n).map(|_| VecDeque::new()).collect();
    let mut open: Vec<bool> = rxs.iter().map(|r| r.is_some()).collect();
    let fill = |i: usize, heads: &mut Vec<VecDeque<Owned>>, open: &mut Vec<bool>| match rxs[i]
        .as_ref()
        .map(|r| r.recv())
    {
        Some(Ok(Sent::Batch(b))) => heads[i].extend(b),
        Some(Ok(Sent::Live(..))) => {}
        _ => open[i] = false,
    };
    // learn the delays from the start of every line
    for i in 0..n {
        while open[i]
            && heads[i].len() < ALIGN_MAX
            && heads[i]
                .back()
                .zip(heads[i].front())
                .is_none_or(|(b, a)| b.key - a.key < ALIGN_US)
        {
            fill(i, &mut heads, &mut open);
        }
    }
    let mut delays = Delays::new(n);
    let first: HashMap<u64, i64> = heads[0].iter().map(|d| (d.hash, d.key)).rev().collect();
    for (i, q) in heads.iter().enumerate().skip(1) {
        for d in q {
            if let Some(k0) = first.get(&d.hash) {
                delays.sample(i, d.key - k0);
            }
        }
    }
    // the datagrams handed on lately, by hash: line and merge time of the first copy
    let mut recent: HashMap<u64, (usize, i64)> = HashMap::new();
    let mut order: VecDeque<(u64, i64)> = VecDeque::new();
    // the file offset reached on each line, for a progress total over all of them
    let mut offsets = vec![0u64; n];
    loop {
        for i in 0..n {
            while open[i] && heads[i].is_empty() {
                fill(i, &mut heads, &mut open);
            }
        }
        let at = |i: usize| heads[i].front().map(|d| (d.key - delays.us[i], i));
        let Some((now, i)) = (0..n).filter_map(at).min() else {
            return;
        };
        let Some(d) = heads[i].pop_front() else {
            return;
        };
        match recent.get(&d.hash) {
            Some(&(0, k0)) if i != 0 => delays.sample(i, d.key - k0),
            Some(&(m, km)) if i == 0 && m != 0 => delays.sample(m, km - d.key),
            Some(_) => {}
            None => {
                recent.insert(d.hash, (i, d.key));
                order.push_back((d.hash, now));
            }
        }
        while order.front().is_some_and(|(_, t)| now - t > REMEMBER_US) {
            if let Some((h, _)) = order.pop_front() {
                recent.remove(&h);
            }
        }
        let mut r = d.as_ref(i);
        if let Some(o) = r.file_offset {
            offsets[i] = o;
            r.file_offset = Some(offsets.iter().sum());
        }
        if f(r).is_break() {
            stop.store(true, Ordering::Relaxed);
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A line of datagrams given in advance: (time of day, payload byte).
    struct Fixed {
        name: String,
        items: Vec<(f64, u16)>,
    }

    impl DatagramSource for Fixed {
        fn name(&self) -> &str {
            &self.name
        }
        fn run(
            &mut self,
            f: &mut dyn FnMut(DatagramRef<'_>) -> ControlFlow<()>,
        ) -> Result<SourceStats, SourceError> {
            let mut stats = SourceStats::default();
            for (k, (t, b)) in self.items.iter().enumerate() {
                let payload = b.to_be_bytes();
                stats.datagrams += 1;
                let d = DatagramRef {
                    line: 0,
                    index: k as u64,
                    file_offset: Some(k as u64),
                    receive_time_s: None,
                    recorded_time_of_day_s: Some(*t),
                    source: None,
                    destination: None,
                    payload: &payload,
                };
                if f(d).is_break() {
                    break;
                }
            }
            Ok(stats)
        }
    }

    fn line(name: &str, items: &[(f64, u16)]) -> Box<dyn DatagramSource> {
        Box::new(Fixed {
            name: name.into(),
            items: items.to_vec(),
        })
    }

    fn merged(lines: Vec<Box<dyn DatagramSource>>) -> Vec<(usize, u16)> {
        let mut l = Lines::new(lines);
        let mut out = Vec::new();
        let stats = l
            .run(&mut |d| {
                out.push((d.line, u16::from_be_bytes([d.payload[0], d.payload[1]])));
                ControlFlow::Continue(())
            })
            .unwrap();
        assert_eq!(stats.datagrams, out.len() as u64);
        out
    }

    #[test]
    fn lines_are_merged_by_time_keeping_each_lines_order() {
        let a = line("a", &[(1.0, 1), (2.0, 2), (4.0, 4)]);
        let b = line("b", &[(1.1, 1), (3.1, 3), (4.1, 4)]);
        assert_eq!(
            merged(vec![a, b]),
            vec![(0, 1), (1, 1), (0, 2), (1, 3), (0, 4), (1, 4)]
        );
    }

    #[test]
    fn a_tie_goes_to_the_lower_line_and_a_long_line_is_read_to_its_end() {
        let items: Vec<(f64, u16)> = (0..2000).map(|k| (k as f64 * 0.01, k as u16)).collect();
        let a = line("a", &items[..10]);
        let b = line("b", &items);
        let out = merged(vec![a, b]);
        assert_eq!(out.len(), 2010);
        assert_eq!(&out[..4], &[(0, 0), (1, 0), (0, 1), (1, 1)]);
        assert!(out[20..].iter().all(|(l, _)| *l == 1));
    }

    #[test]
    fn a_lagging_line_is_read_as_if_it_had_not_lagged() {
        // one feed on two lines, each missing different datagrams; B 150 ms behind A
        let feed: Vec<(f64, u16)> = (0..3000).map(|k| (k as f64 * 0.004, k as u16)).collect();
        let a: Vec<_> = feed.iter().copied().filter(|(_, k)| k % 7 != 3).collect();
        let b: Vec<_> = feed
            .iter()
            .filter(|(_, k)| k % 11 != 5 || k % 7 == 3)
            .map(|(t, k)| (t + 0.150, *k))
            .collect();
        let out = merged(vec![line("a", &a), line("b", &b)]);
        let mut firsts = Vec::new();
        for (_, k) in &out {
            if !firsts.contains(k) {
                firsts.push(*k);
            }
        }
        let want: Vec<u16> = feed.iter().map(|(_, k)| *k).collect();
        assert_eq!(firsts, want, "the first copies come in the feed's order");
        assert_eq!(out.len(), a.len() + b.len());
    }

    #[test]
    fn midnight_does_not_send_a_line_to_the_front() {
        let a = line("a", &[(86_399.0, 1), (1.0, 2), (3.0, 3)]);
        let b = line("b", &[(86_399.5, 9), (2.0, 8)]);
        assert_eq!(
            merged(vec![a, b]),
            vec![(0, 1), (1, 9), (0, 2), (1, 8), (0, 3)]
        );
    }

    #[test]
    fn stopping_the_merge_stops_every_line() {
        let items: Vec<(f64, u16)> = (0..100_000).map(|k| (k as f64 * 0.001, 0)).collect();
        let mut l = Lines::new(vec![line("a", &items), line("b", &items)]);
        let mut n = 0;
        l.run(&mut |_| {
            n += 1;
            if n == 10 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap();
        assert_eq!(n, 10);
        assert_eq!(l.line_stats().len(), 2);
        assert!(l.line_stats().iter().all(|s| s.datagrams < 100_000));
    }
}
