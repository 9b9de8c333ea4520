//! Passing each record once when a feed comes on several redundant lines.
//!
//! Radar and ADS-B data reach a processing centre on two (or more) lines carrying the same
//! records, each line losing some of its own. A record is a copy when it equals, byte for
//! byte, one already passed whose time of day is within the window of the newest time
//! seen: its category, data source (SAC/SIC) and time of day are among those bytes, so two
//! different reports never match, and the window only bounds memory and how late a copy
//! may come. The first copy to arrive passes, whatever its line; the others are dropped and
//! counted against the line that delivered them. A record still in the window when only one
//! line has delivered it is counted as that line's alone when it leaves the window (or at
//! [`Redundancy::finish`]).
//!
//! Hand-written: no crate does record-level de-duplication of ASTERIX; a hash set of the
//! records' bytes with a time-ordered queue is all it needs.

use std::collections::{HashMap, VecDeque};
use std::sync::Arc;

use crate::DecodedRecord;

/// The default window, s: well past a line's lag behind the other (tens to hundreds of
/// milliseconds), well short of a radar's scan.
pub const DEFAULT_WINDOW_S: f64 = 2.0;

/// Records without a time of day (and before the first with one) kept, at most.
pub const UNTIMED_KEPT: usize = 10_000;

/// One line's counts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct LineCounts {
    /// Records the line delivered.
    pub records: u64,
    /// Of them, copies of a record already passed (dropped).
    pub duplicates: u64,
    /// Records no other line delivered (within the window).
    pub only_here: u64,
}

impl LineCounts {
    /// The summary of line `line` (its input `name`):
    /// `line B b.pcap: 81308 records, 79049 duplicates dropped, 2259 only on this line`.
    pub fn describe(&self, line: usize, name: &str) -> String {
        format!(
            "line {} {name}: {} records, {} duplicates dropped, {} only on this line",
            crate::source::line_name(line),
            self.records,
            self.duplicates,
            self.only_here
        )
    }
}

#[derive(Debug)]
struct Seen {
    time_s: f64,
    /// The lines that delivered it (bit per line; lines beyond 63 share the last bit).
    lines: u64,
}

/// Drops the copies of records already passed (see the module doc).
#[derive(Debug)]
pub struct Redundancy {
    window_s: f64,
    seen: HashMap<Arc<[u8]>, Seen>,
    order: VecDeque<Arc<[u8]>>,
    newest_s: f64,
    lines: Vec<LineCounts>,
    scratch: Vec<u8>,
}

impl Redundancy {
    /// A de-duplicator with a window of `window_s` seconds (non-finite or negative: the
    /// default).
    pub fn new(window_s: f64) -> Self {
        Redundancy {
            window_s: if window_s.is_finite() && window_s >= 0.0 {
                window_s
            } else {
                DEFAULT_WINDOW_S
            },
            seen: HashMap::new(),
            order: VecDeque::new(),
            newest_s: f64::NAN,
            lines: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// Whether the record from `line` is to be passed: false for a copy of one passed
    /// within the window.
    pub fn pass(&mut self, line: usize, r: &DecodedRecord<'_, '_>) -> bool {
        if self.lines.len() <= line {
            self.lines.resize(line + 1, LineCounts::default());
        }
        self.lines[line].records += 1;
        let bit = 1u64 << line.min(63);
        let t = r.record.time_of_day_s().unwrap_or(self.newest_s);
        self.scratch.clear();
        self.scratch.push(r.record.category());
        self.scratch.extend_from_slice(r.bytes);
        if let Some(seen) = self.seen.get_mut(self.scratch.as_slice()) {
            seen.lines |= bit;
            self.lines[line].duplicates += 1;
            return false;
        }
        // the newest time goes forward, across midnight too
        if t.is_finite() && (!self.newest_s.is_finite() || age(t, self.newest_s) > 0.0) {
            self.newest_s = t;
        }
        let key: Arc<[u8]> = Arc::from(self.scratch.as_slice());
        self.seen.insert(
            key.clone(),
            Seen {
                time_s: t,
                lines: bit,
            },
        );
        self.order.push_back(key);
        self.expire(false);
        true
    }

    /// Forgets the records that left the window (all of them with `all`).
    fn expire(&mut self, all: bool) {
        while let Some(front) = self.order.front() {
            let Some(seen) = self.seen.get(front) else {
                self.order.pop_front();
                continue;
            };
            // a record without a time of day (CAT001) is kept for as many records as fit
            let old = if seen.time_s.is_finite() && self.newest_s.is_finite() {
                age(self.newest_s, seen.time_s) > self.window_s
            } else {
                self.order.len() > UNTIMED_KEPT
            };
            if !(all || old) {
                break;
            }
            if seen.lines.count_ones() == 1 {
                let line = seen.lines.trailing_zeros() as usize;
                if let Some(c) = self.lines.get_mut(line) {
                    c.only_here += 1;
                }
            }
            if let Some(k) = self.order.pop_front() {
                self.seen.remove(&k);
            }
        }
    }

    /// Ends the input: the records still in the window are counted.
    pub fn finish(&mut self) {
        self.expire(true);
    }

    /// Each line's counts so far (lines never heard from are absent beyond the last heard).
    pub fn lines(&self) -> &[LineCounts] {
        &self.lines
    }

    /// Records held in the window now.
    pub fn held(&self) -> usize {
        self.seen.len()
    }
}

/// How much older `then` is than `now`, s, on a clock that wraps at midnight.
fn age(now: f64, then: f64) -> f64 {
    let d = now - then;
    if d > crate::DAY_S / 2.0 {
        d - crate::DAY_S
    } else if d < -crate::DAY_S / 2.0 {
        d + crate::DAY_S
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Decoder;
    use crate::cat048::Cat048Record;
    use crate::item::{DataSourceId, TimeOfDay};

    fn plot(sic: u8, t: f64) -> Vec<u8> {
        let r = Cat048Record {
            i010: Some(DataSourceId { sac: 1, sic }),
            i140: Some(TimeOfDay { time_of_day_s: t }),
            ..Default::default()
        };
        let mut out = Vec::new();
        crate::write_block(48, &mut out, |o| r.encode(o)).unwrap();
        out
    }

    /// Passes each record of each (line, datagram) and returns which passed.
    fn run(red: &mut Redundancy, input: &[(usize, Vec<u8>)]) -> Vec<bool> {
        let mut d = Decoder::default();
        let mut out = Vec::new();
        for (line, bytes) in input {
            d.decode(bytes, 0, |r| out.push(red.pass(*line, &r)), |_| {});
        }
        out
    }

    #[test]
    fn a_copy_on_the_other_line_is_dropped_and_counted_there() {
        let mut red = Redundancy::new(2.0);
        let got = run(
            &mut red,
            &[
                (0, plot(1, 10.0)),
                (1, plot(1, 10.0)),
                (1, plot(1, 10.5)),
                (0, plot(2, 10.5)),
                (0, plot(1, 10.5)),
            ],
        );
        assert_eq!(got, [true, false, true, true, false]);
        red.finish();
        assert_eq!(
            red.lines(),
            [
                LineCounts {
                    records: 3,
                    duplicates: 1,
                    only_here: 1
                },
                LineCounts {
                    records: 2,
                    duplicates: 1,
                    only_here: 0
                }
            ]
        );
        assert_eq!(red.held(), 0);
    }

    #[test]
    fn a_copy_later_than_the_window_passes_and_memory_stays_bounded() {
        let mut red = Redundancy::new(1.0);
        let mut input = vec![(0, plot(1, 100.0))];
        input.extend((0..500).map(|k| (0, plot(2, 100.0 + k as f64 * 0.01))));
        input.push((1, plot(1, 100.0)));
        let got = run(&mut red, &input);
        assert!(got.iter().all(|p| *p), "the late copy passes");
        assert!(red.held() <= 102, "held {}", red.held());
    }

    #[test]
    fn the_window_runs_across_midnight() {
        let mut red = Redundancy::new(2.0);
        let got = run(
            &mut red,
            &[
                (0, plot(1, 86_399.5)),
                (0, plot(1, 0.5)),
                (1, plot(1, 86_399.5)),
                (0, plot(1, 5.0)),
                (1, plot(1, 86_399.5)),
            ],
        );
        assert_eq!(got, [true, true, false, true, true]);
    }

    #[test]
    fn records_without_a_time_of_day_are_still_found_twice() {
        use crate::cat001::Cat001PlotRecord;
        let plot001 = |rho: f64| {
            let r = Cat001PlotRecord {
                i010: Some(DataSourceId { sac: 1, sic: 9 }),
                i040: Some(crate::cat001::MeasuredPolar {
                    rho_m: rho,
                    theta_rad: 0.5,
                }),
                ..Default::default()
            };
            let mut out = Vec::new();
            crate::write_block(1, &mut out, |o| r.encode(o)).unwrap();
            out
        };
        let mut red = Redundancy::new(2.0);
        let got = run(
            &mut red,
            &[
                (0, plot001(10_000.0)),
                (0, plot001(20_000.0)),
                (1, plot001(10_000.0)),
            ],
        );
        assert_eq!(got, [true, true, false]);
        red.finish();
        assert_eq!(red.lines()[0].only_here, 1);
    }
}
