//! The Markdown tables: the aircraft (address, callsign, UL ± σ, truth) and the live system
//! tracks, with when the tracks table is due and which tracks it keeps.

use std::collections::BTreeMap;

/// One aircraft's line in the table.
#[derive(Default, Clone)]
pub(crate) struct AircraftRow {
    pub(crate) callsign: String,
    pub(crate) address: String,
    pub(crate) ul_s: Option<(f64, f64, bool)>,
    pub(crate) truth_ul_s: Option<f64>,
}

/// The aircraft table (Markdown): one line per aircraft, by entity id.
pub(crate) fn aircraft_table(aircraft: &BTreeMap<String, AircraftRow>) -> String {
    let mut s = String::from(
        "| aircraft | callsign | UL (ms) | σ (ms) | truth (ms) |\n|---|---|---:|---:|---:|\n",
    );
    for (id, r) in aircraft {
        let addr = if r.address.is_empty() {
            id.to_ascii_uppercase()
        } else {
            r.address.clone()
        };
        let (ul, sg) = match r.ul_s {
            Some((u, g, fin)) => (
                format!("{:.1}{}", u * 1e3, if fin { "" } else { " (provisional)" }),
                format!("{:.1}", g * 1e3),
            ),
            None => ("–".into(), "–".into()),
        };
        let tr = r
            .truth_ul_s
            .map_or("–".into(), |t| format!("{:.1}", t * 1e3));
        s.push_str(&format!(
            "| {addr} | {} | {ul} | {sg} | {tr} |\n",
            r.callsign
        ));
    }
    s
}

/// A system track's line in the tracks table: its latest message.
pub(crate) type TrackRow = survfuse_ros::msg::SystemTrack;

/// Data time between two logs of the tracks table, ns.
const TRACKS_TABLE_EVERY_NS: i64 = 10_000_000_000;

/// A track not updated for this long (data time, ns) is off the table: deleted.
const TRACKS_TABLE_KEEP_NS: i64 = 30_000_000_000;

/// The live system tracks by number, and when their table was last logged.
#[derive(Default)]
pub(crate) struct TracksTable {
    tracks: BTreeMap<u16, TrackRow>,
    logged_ns: Option<i64>,
    dirty: bool,
}

impl TracksTable {
    /// Takes a track's latest message at data time `ns`; true when the table is due (every
    /// [`TRACKS_TABLE_EVERY_NS`] of data since it was last logged, or since the first track).
    pub(crate) fn update(&mut self, m: &TrackRow, ns: i64) -> bool {
        self.tracks.insert(m.track_number, m.clone());
        self.dirty = true;
        let last = *self.logged_ns.get_or_insert(ns);
        ns - last >= TRACKS_TABLE_EVERY_NS
    }

    /// The table at data time `ns`, without the tracks not updated for
    /// [`TRACKS_TABLE_KEEP_NS`]; it counts as logged.
    pub(crate) fn at(&mut self, ns: i64) -> String {
        self.tracks
            .retain(|_, t| ns - (t.header.stamp.unix_s() * 1e9) as i64 <= TRACKS_TABLE_KEEP_NS);
        let doc = tracks_table(self.tracks.values());
        self.logged_ns = Some(ns);
        self.dirty = false;
        doc
    }

    /// When tracks changed since the table was last logged: the time to log it at, the
    /// latest track's (`otherwise` without tracks).
    pub(crate) fn pending(&self, otherwise: i64) -> Option<i64> {
        self.dirty.then(|| {
            self.tracks
                .values()
                .map(|t| (t.header.stamp.unix_s() * 1e9) as i64)
                .max()
                .unwrap_or(otherwise)
        })
    }
}

/// The tracks table: one line per system track, as its latest message has it.
fn tracks_table<'a>(tracks: impl Iterator<Item = &'a TrackRow>) -> String {
    let mut s = String::from(
        "| track | address | callsign | Mode 3/A | FL | speed (kt) | course (°, plane) | movement | sensors (age, s) | updates |\n|---:|---|---|---|---:|---:|---:|---|---|---:|\n",
    );
    for t in tracks {
        let addr = if t.has_target_address {
            format!("{:06X}", t.target_address)
        } else {
            "–".into()
        };
        let m3a = if t.has_mode_3a {
            format!("{:04o}", t.mode_3a)
        } else {
            "–".into()
        };
        let fl = if t.has_height {
            format!("{:.0}", t.flight_level)
        } else {
            "–".into()
        };
        let speed_kt = t.vx_mps.hypot(t.vy_mps) / 0.514_444;
        let course = t.vx_mps.atan2(t.vy_mps).to_degrees().rem_euclid(360.0);
        let sensors: Vec<String> = t
            .sensors
            .iter()
            .zip(&t.sensor_ages_s)
            .map(|(n, a)| format!("{n} {a:.1}"))
            .collect();
        s.push_str(&format!(
            "| {} | {addr} | {} | {m3a} | {fl} | {speed_kt:.0} | {course:.0} | {} ({:.0} % turn) | {} | {} |\n",
            t.track_number,
            t.callsign.trim(),
            t.turn,
            t.turn_probability * 100.0,
            sensors.join(", "),
            t.updates
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use survfuse_ros::msg::{Header, Time};

    #[test]
    fn the_aircraft_table_marks_provisional_and_missing_values() {
        let mut rows = BTreeMap::new();
        rows.insert(
            "a1234_0".to_string(),
            AircraftRow {
                ul_s: Some((0.25, 0.05, true)),
                ..Default::default()
            },
        );
        rows.insert(
            "3c65a1".to_string(),
            AircraftRow {
                callsign: "AFR123".into(),
                address: "3C65A1".into(),
                ul_s: Some((0.0121, 0.0034, false)),
                truth_ul_s: Some(0.012),
            },
        );
        assert_eq!(
            aircraft_table(&rows),
            "| aircraft | callsign | UL (ms) | σ (ms) | truth (ms) |\n\
             |---|---|---:|---:|---:|\n\
             | 3C65A1 | AFR123 | 12.1 (provisional) | 3.4 | 12.0 |\n\
             | A1234_0 |  | 250.0 | 50.0 | – |\n"
        );
    }

    fn track(number: u16, t_s: f64) -> TrackRow {
        TrackRow {
            header: Header {
                stamp: Time::from_unix_s(1_772_438_400.0 + t_s),
                frame_id: String::new(),
            },
            track_number: number,
            ..Default::default()
        }
    }

    fn ns(t_s: f64) -> i64 {
        ((1_772_438_400.0 + t_s) * 1e9) as i64
    }

    #[test]
    fn the_tracks_table_is_due_every_ten_seconds_and_drops_stale_tracks() {
        let mut t = TracksTable::default();
        assert_eq!(t.pending(7), None);
        assert!(!t.update(&track(1, 0.0), ns(0.0)));
        assert_eq!(t.pending(7), Some(ns(0.0)));
        assert!(!t.update(&track(2, 9.0), ns(9.0)));
        assert!(t.update(&track(1, 10.0), ns(10.0)));
        let doc = t.at(ns(10.0));
        assert_eq!(doc.lines().count(), 4, "{doc}");
        assert_eq!(t.pending(7), None);
        assert!(!t.update(&track(2, 19.0), ns(19.0)));
        assert!(t.update(&track(2, 41.0), ns(41.0)));
        // track 1, last at 10 s, is 31 s old
        let doc = t.at(ns(41.0));
        assert_eq!(doc.lines().count(), 3, "{doc}");
        assert!(doc.contains("\n| 2 |"), "{doc}");
    }

    #[test]
    fn a_track_line_has_the_kinematics_in_aviation_units() {
        let m = TrackRow {
            track_number: 12,
            has_target_address: true,
            target_address: 0xA1,
            has_mode_3a: true,
            mode_3a: 0o17,
            has_height: true,
            flight_level: 99.6,
            vx_mps: -100.0,
            vy_mps: 0.0,
            callsign: " X1 ".into(),
            turn: "left".into(),
            turn_probability: 0.9,
            updates: 3,
            ..Default::default()
        };
        let doc = tracks_table(std::iter::once(&m));
        assert_eq!(
            doc.lines().nth(2),
            Some("| 12 | 0000A1 | X1 | 0017 | 100 | 194 | 270 | left (90 % turn) |  | 3 |")
        );
    }
}
