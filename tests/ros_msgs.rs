//! The Rust message structs against `msg/*.msg`: each message, serialized to CDR by the same
//! serde path ros2-client uses, is decoded by a reader driven only by the parsed `.msg`
//! definitions, and every field (name, order, type) must come back as the struct has it.

use serde_json::{Value, json};
use survfuse::ros::msg::{self, RosMessage};
use survfuse::ros::msgdef::{self, Array, Base};

struct Reader<'a> {
    b: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn align(&mut self, n: usize) {
        self.pos = self.pos.div_ceil(n) * n;
    }
    fn take(&mut self, n: usize) -> &[u8] {
        self.align(n.min(8));
        let s = &self.b[self.pos..self.pos + n];
        self.pos += n;
        s
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take(4).try_into().unwrap())
    }
    fn primitive(&mut self, t: &str) -> Value {
        match t {
            "bool" => json!(self.take(1)[0] != 0),
            "byte" | "uint8" | "char" => json!(self.take(1)[0]),
            "int8" => json!(self.take(1)[0] as i8),
            "uint16" => json!(u16::from_le_bytes(self.take(2).try_into().unwrap())),
            "int16" => json!(i16::from_le_bytes(self.take(2).try_into().unwrap())),
            "uint32" => json!(self.u32()),
            "int32" => json!(i32::from_le_bytes(self.take(4).try_into().unwrap())),
            "uint64" => json!(u64::from_le_bytes(self.take(8).try_into().unwrap())),
            "int64" => json!(i64::from_le_bytes(self.take(8).try_into().unwrap())),
            "float32" => json!(f32::from_le_bytes(self.take(4).try_into().unwrap())),
            "float64" => json!(f64::from_le_bytes(self.take(8).try_into().unwrap())),
            "string" => {
                let n = self.u32() as usize;
                let s = &self.b[self.pos..self.pos + n];
                self.pos += n;
                assert_eq!(s.last(), Some(&0), "string not NUL-terminated");
                json!(std::str::from_utf8(&s[..n - 1]).unwrap())
            }
            other => panic!("primitive {other}"),
        }
    }
    fn value(&mut self, base: &Base) -> Value {
        match base {
            Base::Primitive(p) => self.primitive(p),
            Base::Message(m) => self.message(m),
        }
    }
    fn message(&mut self, full: &str) -> Value {
        let (pkg, name) = full.split_once('/').unwrap();
        let fields = msgdef::parse(pkg, name, msgdef::definition(full).unwrap()).unwrap();
        let mut obj = serde_json::Map::new();
        for f in fields {
            let v = match f.array {
                Array::None => self.value(&f.base),
                Array::Fixed(n) => Value::Array((0..n).map(|_| self.value(&f.base)).collect()),
                Array::Dynamic => {
                    let n = self.u32();
                    Value::Array((0..n).map(|_| self.value(&f.base)).collect())
                }
            };
            obj.insert(f.name, v);
        }
        Value::Object(obj)
    }
}

fn check<T: RosMessage>(m: &T) -> usize {
    let bytes = cdr_encoding::to_vec::<T, byteorder::LittleEndian>(m).unwrap();
    let mut r = Reader { b: &bytes, pos: 0 };
    let decoded = r.message(&format!("{}/{}", T::PACKAGE, T::NAME));
    assert_eq!(
        r.pos,
        bytes.len(),
        "{}: bytes left over or missing",
        T::NAME
    );
    let ours = serde_json::to_value(m).unwrap();
    assert_eq!(decoded, ours, "{} differs from its .msg", T::NAME);
    // and back: CDR bytes deserialize to the same value
    let (back, _) = cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(&bytes).unwrap();
    assert_eq!(serde_json::to_value(&back).unwrap(), ours);
    bytes.len()
}

#[test]
fn every_message_matches_its_definition() {
    use survfuse::pipeline::{self, AdsbParams, ChainParams};
    use survfuse::ros::convert;
    let s = survfuse::sim::Scenario::load("smoke").unwrap();
    let sim = survfuse::sim::Simulation::run(&s).unwrap();
    let mut o = survfuse::report::ReportOptions::for_plane(s.plane());
    o.sensors = sim.sensors();
    let reps = pipeline::reports(sim.datagrams.iter().map(|d| d.bytes.as_slice()), o).reports;
    let res = pipeline::full(&reps, &ChainParams::default(), &AdsbParams::default());
    let days = 20_000;
    let plane = s.plane();
    let mut n = 0;
    check(&msg::AsterixPacket {
        header: convert::header(days, 28_800.5),
        source: "udp://127.0.0.1:8601".into(),
        sequence: 42,
        data: sim.datagrams[0].bytes.clone(),
    });
    let ingested = convert::Ingested {
        sequence: 7,
        topic_sequence: 3,
        received: msg::Time::from_unix_s(1.8e9 + 0.25),
    };
    let mut plots = msg::RadarPlotArray {
        header: convert::header(days, 28_800.5),
        sequence: 4,
        plots: Vec::new(),
    };
    let mut adsb = msg::AdsbReportArray {
        header: convert::header(days, 28_800.5),
        sequence: 5,
        reports: Vec::new(),
    };
    for r in reps.iter().take(50) {
        if let Some(m) = convert::radar_plot(r, days, &plane, ingested) {
            check(&m);
            plots.plots.push(m);
            n += 1;
        }
        if let Some(m) = convert::adsb_report(r, days, &plane, ingested) {
            check(&m);
            adsb.reports.push(m);
            n += 1;
        }
    }
    assert!(!plots.plots.is_empty() && !adsb.reports.is_empty());
    check(&plots);
    check(&adsb);
    let seg = convert::segment(&res.bias.segments[0], days, &plane);
    assert!(!seg.plots.is_empty() && !seg.adsb.is_empty());
    check(&seg);
    let piece = convert::event(
        &survfuse::stream::TrackEvent::Piece {
            seq: 11,
            piece: res.pieces[0].clone(),
            noise: res.bias.noise.clone(),
        },
        days,
        &plane,
    );
    assert!(!piece.noise.is_empty() && !piece.plots.is_empty());
    check(&piece.noise[0]);
    check(&piece);
    check(&convert::trajectory_bias(&res.bias.trajectories[0], days));
    let sb = convert::sensor_bias(
        &survfuse::estimate::bias::BiasSet::diagonal(res.bias.sensors.clone()),
        &res.bias.noise,
        "information",
        12,
        (40, true),
        true,
        days,
        29_000.0,
    );
    check(&sb.radars[0]);
    check(&sb);
    check(&convert::latency(&res.latency[0], true, days, 29_000.0));
    let rt = convert::reference(&res.references[0], days, &plane);
    check(&rt.points[0]);
    check(&rt);
    check(&msg::CorrectedPlot {
        header: convert::header_in(days, 28_800.25, &plane),
        sequence: 5,
        sac: 20,
        sic: 1,
        callsign: "AFR123".into(),
        covariance_m2: [1.0, 2.0, 2.0, 5.0],
        bias: [1.0, 2e-5, 3e-4, 4e-4, 5e-4, 0.06],
        bias_version: 9,
        corrected: true,
        has_ground_vector: true,
        ground_speed_mps: 231.5,
        track_angle_rad: 4.1,
        has_track_angle_rate: true,
        track_angle_rate_rad_s: -0.05,
        received: msg::Time::from_unix_s(1.8e9),
        published: msg::Time::from_unix_s(1.8e9 + 0.003),
        ..Default::default()
    });
    check(&msg::CorrectedAdsbReport {
        header: convert::header_in(days, 28_800.25, &plane),
        sequence: 6,
        target_address: 0x3C65A1,
        model: "latency".into(),
        latency_s: 0.3,
        latency_sigma_s: 0.01,
        corrected: true,
        covariance_m2: [151.0, 0.5, 0.5, 160.0],
        ..Default::default()
    });
    let mut c = survfuse::nodes::counters::Counters::default();
    c.got("/surveillance/segments");
    c.sent("/surveillance/radar/bias");
    check(&c.status("radar_bias_estimator", 0.5, true, "done".into(), days, 1.0));
    assert!(n >= 50);
    // the traffic message, and the same bytes under MAVROS's type name
    let vehicle = msg::AdsbVehicle {
        header: convert::header_in(days, 28_800.5, &plane),
        icao_address: 0x3C65A1,
        callsign: "DLH4AB".into(),
        latitude: 44.5,
        longitude: 5.25,
        altitude: 11_277.6,
        heading: 173.9,
        hor_velocity: 223.7,
        ver_velocity: -5.5,
        altitude_type: 1,
        emitter_type: 0,
        tslc: survfuse::ros::stdmsg::Duration {
            sec: 0,
            nanosec: 639_200,
        },
        flags: 0xBF,
        squawk: 7000,
    };
    check(&vehicle);
    assert_eq!(
        cdr_encoding::to_vec::<_, byteorder::LittleEndian>(&vehicle).unwrap(),
        cdr_encoding::to_vec::<_, byteorder::LittleEndian>(&msg::MavrosAdsbVehicle(
            vehicle.clone()
        ))
        .unwrap()
    );
    // the standard messages standard_outputs publishes
    use survfuse::ros::stdmsg;
    check(&stdmsg::NavSatFix {
        header: convert::header_in(days, 28_800.5, &plane),
        status: stdmsg::NavSatStatus {
            status: -1,
            service: 1,
        },
        latitude: 44.5,
        longitude: 5.25,
        altitude: 11_000.0,
        position_covariance: [1.0, 2.0, 0.0, 2.0, 5.0, 0.0, 0.0, 0.0, 529.0],
        position_covariance_type: 1,
    });
    check(&stdmsg::MarkerArray {
        markers: vec![
            stdmsg::Marker {
                ns: "aircraft".into(),
                id: 7,
                kind: stdmsg::marker::ARROW,
                pose: stdmsg::Pose {
                    position: stdmsg::Point {
                        x: 1.0,
                        y: 2.0,
                        z: 3.0,
                    },
                    orientation: stdmsg::Quaternion::yaw(0.5),
                },
                color: stdmsg::ColorRGBA {
                    r: 0.25,
                    g: 0.75,
                    b: 0.25,
                    a: 1.0,
                },
                points: vec![stdmsg::Point::default(); 2],
                text: "AFR123".into(),
                ..Default::default()
            },
            stdmsg::Marker::default(),
        ],
    });
    // the standard dependencies as ROS 2 defines them
    check(&msg::Header {
        stamp: msg::Time {
            sec: -3,
            nanosec: 7,
        },
        frame_id: "x".into(),
    });
}

/// `AdsbVehicle` has the fields of `mavros_msgs/ADSBVehicle` (mavros 2.x, ROS 2), in its
/// order and with its types — what makes `traffic_type:=mavros` the same bytes MAVROS reads.
#[test]
fn the_traffic_message_is_laid_out_as_mavros_adsb_vehicle() {
    let mavros = [
        ("header", "std_msgs/Header"),
        ("icao_address", "uint32"),
        ("callsign", "string"),
        ("latitude", "float64"),
        ("longitude", "float64"),
        ("altitude", "float32"),
        ("heading", "float32"),
        ("hor_velocity", "float32"),
        ("ver_velocity", "float32"),
        ("altitude_type", "uint8"),
        ("emitter_type", "uint8"),
        ("tslc", "builtin_interfaces/Duration"),
        ("flags", "uint16"),
        ("squawk", "uint16"),
    ];
    let ours = msgdef::parse(
        "survfuse_msgs",
        "AdsbVehicle",
        msgdef::definition("survfuse_msgs/AdsbVehicle").unwrap(),
    )
    .unwrap();
    let ours: Vec<(String, String)> = ours
        .into_iter()
        .map(|f| {
            assert_eq!(f.array, Array::None, "{}", f.name);
            let ty = match f.base {
                Base::Primitive(p) => p,
                Base::Message(m) => m,
            };
            (f.name, ty)
        })
        .collect();
    let want: Vec<(String, String)> = mavros
        .iter()
        .map(|(n, t)| (n.to_string(), t.to_string()))
        .collect();
    assert_eq!(ours, want);
}
