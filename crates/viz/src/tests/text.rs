//! Text: the aircraft table, the tracks table and the nodes' log.

use survfuse_ros::msg::{AdsbReport, LatencyEstimate, StreamStatus, SystemTrack};

use super::*;

#[test]
fn the_aircraft_table_has_address_callsign_and_ul() {
    let (_, r) = record("aircraft-table", |l| {
        l.adsb(&AdsbReport {
            header: header(28_800.0),
            target_address: 0x3C_65A1,
            has_target_address: true,
            callsign: "AFR123".into(),
            ..Default::default()
        })?;
        // a report without a callsign changes nothing
        l.adsb(&AdsbReport {
            header: header(28_801.0),
            target_address: 0x40_0001,
            has_target_address: true,
            ..Default::default()
        })?;
        l.latency(&LatencyEstimate {
            header: header(28_900.0),
            target: "A1234#0".into(),
            latency_s: 0.2,
            sigma_s: 0.05,
            r#final: true,
            ..Default::default()
        })?;
        l.latency(&LatencyEstimate {
            header: header(28_950.0),
            target: "3C65A1".into(),
            callsign: "AFR123".into(),
            latency_s: 0.01234,
            sigma_s: 0.0031,
            ..Default::default()
        })
    });
    assert_eq!(
        listing_under(&r.recording, "aircraft"),
        "aircraft rows=1 static=0 [log_time,time] TextDocument:media_type TextDocument:text\n"
    );
    let docs = r.recording.texts("aircraft", "TextDocument:text");
    assert_eq!(
        docs,
        ["| aircraft | callsign | UL (ms) | σ (ms) | truth (ms) |\n\
          |---|---|---:|---:|---:|\n\
          | 3C65A1 | AFR123 | 12.3 (provisional) | 3.1 | – |\n\
          | A1234#0 |  | 200.0 | 50.0 | – |\n"]
    );
    assert_eq!(
        r.recording.texts("aircraft", "TextDocument:media_type"),
        ["text/markdown"]
    );
    // at the latest time a status or the tracks table set, none here: 0 (the points and
    // series carry their own times and do not move it)
    assert_eq!(r.recording.times("aircraft", "time"), [0]);
}

fn track(t: f64, number: u16, address: Option<u32>) -> SystemTrack {
    SystemTrack {
        mode_3a: 0o1234,
        has_mode_3a: number == 7,
        callsign: "AFR123  ".into(),
        flight_level: 350.0,
        has_height: address.is_some(),
        vx_mps: 100.0,
        vy_mps: 100.0,
        turn: "straight".into(),
        turn_probability: 0.125,
        sensors: vec!["20/1".into(), "20/101".into()],
        sensor_ages_s: vec![1.25, 0.5],
        updates: u64::from(number) * 10,
        ..system_track(t, number, address)
    }
}

#[test]
fn the_tracks_table_every_ten_seconds_of_data_without_stale_tracks() {
    let (_, r) = record("tracks-table", |l| {
        l.system_track(&track(28_800.0, 7, None))?;
        for i in 0..=9 {
            l.system_track(&track(28_800.0 + 5.0 * f64::from(i), 1, Some(0x3C_65A1)))?;
        }
        Ok(())
    });
    let rec = &r.recording;
    assert_eq!(
        listing_under(rec, "tracks"),
        "tracks rows=5 static=0 [log_time,time] TextDocument:media_type TextDocument:text\n"
    );
    // at 10, 20, 30 and 40 s of data, and the last state (45 s) at the end
    assert_eq!(
        rec.times("tracks", "time"),
        [28_810.0, 28_820.0, 28_830.0, 28_840.0, 28_845.0].map(ns)
    );
    let docs = rec.texts("tracks", "TextDocument:text");
    assert_eq!(docs.len(), 5);
    assert_eq!(
        docs[0],
        "| track | address | callsign | Mode 3/A | FL | speed (kt) | course (°, plane) | movement | sensors (age, s) | updates |\n\
    |---:|---|---|---|---:|---:|---:|---|---|---:|\n\
    | 1 | 3C65A1 | AFR123 | – | 350 | 275 | 45 | straight (12 % turn) | 20/1 1.2, 20/101 0.5 | 10 |\n\
    | 7 | – | AFR123 | 1234 | – | 275 | 45 | straight (12 % turn) | 20/1 1.2, 20/101 0.5 | 70 |\n"
    );
    // track 7, last seen at 0 s, is kept for 30 s of data and gone after
    assert!(docs[2].contains("| 7 |"), "{}", docs[2]);
    assert!(!docs[3].contains("| 7 |"), "{}", docs[3]);
    assert!(docs[4].contains("| 1 | 3C65A1 |"), "{}", docs[4]);
}

fn status(node: &str, eos: bool, message: &str) -> StreamStatus {
    StreamStatus {
        header: header(28_900.0),
        node: node.into(),
        end_of_stream: eos,
        message: message.into(),
        ..Default::default()
    }
}

#[test]
fn status_messages_and_ends_of_stream_go_to_the_log() {
    let (_, r) = record("status", |l| {
        // progress only: nothing to say
        l.status(&status("ingest", false, ""))?;
        l.status(&status("ingest", false, "50 % done"))?;
        l.status(&status("bias", true, ""))?;
        l.status(&status("reference", true, "12 pieces"))
    });
    assert_eq!(
        listing(&r.recording),
        "log rows=3 static=0 [log_time,time] TextLog:text\n"
    );
    assert_eq!(
        r.recording.texts("log", "TextLog:text"),
        [
            "ingest: 50 % done",
            "bias: end of stream. ",
            "reference: end of stream. 12 pieces"
        ]
    );
    assert_eq!(r.recording.times("log", "time"), [ns(28_900.0); 3]);
}
