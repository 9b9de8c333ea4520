//! The simulator against its own truth: geometry closes exactly without noise, noise and
//! latency come out as configured, the ASTERIX it writes decodes to the truth, and the same
//! seed gives the same bytes.

mod common;

use std::collections::BTreeMap;

use survfuse::asterix::{Decoder, Record};
use survfuse::geo::{Geodetic, PlanePoint, RadarSite};
use survfuse::sim::radar::RadarBias;
use survfuse::sim::scenario::{AircraftConfig, PositionItem};
use survfuse::sim::trajectory::{FlightPlan, Leg};
use survfuse::sim::{Scenario, Simulation};

/// The files a simulation writes.
const SIM_FILES: [&str; 5] = [
    "asterix.ast",
    "asterix.pcap",
    "truth.jsonl",
    "sensors.json",
    "manifest.json",
];

fn quiet(mut s: Scenario) -> Scenario {
    for r in &mut s.radars {
        r.sigma_range_m = 0.0;
        r.sigma_azimuth_deg = 0.0;
        r.range_bias_m = 0.0;
        r.range_gain = 0.0;
        r.azimuth_bias_deg = 0.0;
        r.eccentricity_sin_deg = 0.0;
        r.eccentricity_cos_deg = 0.0;
        r.time_offset_s = 0.0;
        r.detection_probability = 1.0;
    }
    s.adsb.gnss_sigma_m = 0.0;
    s.adsb.ground_speed_sigma_mps = 0.0;
    s.adsb.track_sigma_deg = 0.0;
    if let Some(r) = &mut s.traffic.random {
        r.latency_min_s = 0.0;
        r.latency_max_s = 0.0;
    }
    s
}

/// An aircraft flying north 380–420 km east of R1 (beyond R2), level, with a turn.
fn far_aircraft(latency_s: f64) -> AircraftConfig {
    AircraftConfig {
        address: Some("4B1234".into()),
        callsign: Some("SWR99".into()),
        mode_3a: "4321".into(),
        adsb: true,
        ehs: true,
        latency_s,
        nacp: 9,
        position_item: PositionItem::I131,
        plan: FlightPlan {
            start_s: 5.0,
            start: PlanePoint {
                x_m: 280_000.0,
                y_m: -60_000.0,
            },
            heading_deg: 10.0,
            speed_mps: 240.0,
            flight_level: 390.0,
            legs: vec![
                Leg::Straight { duration_s: 150.0 },
                Leg::Turn {
                    angle_deg: 60.0,
                    rate_deg_s: Some(3.0),
                    bank_deg: None,
                },
                Leg::Straight { duration_s: 100.0 },
            ],
        },
    }
}

fn dist_m(site: &RadarSite, a: &Geodetic, b: &Geodetic) -> f64 {
    let (p, q) = (
        site.frame().to_enu(&a.to_ecef()),
        site.frame().to_enu(&b.to_ecef()),
    );
    ((p.e_m - q.e_m).powi(2) + (p.n_m - q.n_m).powi(2) + (p.u_m - q.u_m).powi(2)).sqrt()
}

#[test]
fn noiseless_reports_convert_back_to_the_truth() {
    let mut s = quiet(Scenario::load("smoke").unwrap());
    s.traffic.aircraft.push(far_aircraft(0.0));
    let sim = Simulation::run(&s).unwrap();
    let plane = s.plane();
    let mut worst = 0.0f64;
    let mut max_range = 0.0f64;
    for r in &sim.radar_reports {
        let site = RadarSite::new(s.radars[r.radar].position());
        let g = site.locate(r.range_m, r.azimuth_rad, r.height_m).unwrap();
        let st = sim.aircraft[r.aircraft]
            .trajectory
            .state(r.t_detect_s)
            .unwrap();
        let truth = plane.unproject(&st.position, st.height_m);
        worst = worst.max(dist_m(&site, &g, &truth));
        max_range = max_range.max(r.range_m);
    }
    assert!(max_range > 390_000.0, "farthest report at {max_range} m");
    assert!(
        worst < 0.5,
        "radar: worst {worst} m (farthest {max_range} m)"
    );
    let mut worst_adsb = 0.0f64;
    for r in &sim.adsb_reports {
        let st = sim.aircraft[r.aircraft]
            .trajectory
            .state(r.t_report_s)
            .unwrap();
        let truth = plane.unproject(&st.position, st.height_m);
        let site = RadarSite::new(s.adsb_stations[r.station].position());
        worst_adsb = worst_adsb.max(dist_m(&site, &r.position, &truth));
    }
    assert!(worst_adsb < 0.5, "ADS-B: worst {worst_adsb} m");
    eprintln!(
        "radar worst {worst:.2e} m up to {:.0} km; ADS-B worst {worst_adsb:.2e} m",
        max_range / 1e3
    );
}

#[test]
fn each_bias_term_shows_exactly_as_injected() {
    let base = quiet(Scenario::load("smoke").unwrap());
    let clean = Simulation::run(&base).unwrap();
    type SetTerm = fn(&mut survfuse::sim::scenario::RadarConfig);
    let terms: [(&str, SetTerm); 6] = [
        ("range_bias_m", |r| r.range_bias_m = 75.0),
        ("range_gain", |r| r.range_gain = 2.0e-4),
        ("azimuth_bias", |r| r.azimuth_bias_deg = 0.1),
        ("eccentricity_sin", |r| r.eccentricity_sin_deg = 0.05),
        ("eccentricity_cos", |r| r.eccentricity_cos_deg = -0.04),
        ("time_offset_s", |r| r.time_offset_s = 0.25),
    ];
    for (name, set) in terms {
        let mut s = base.clone();
        set(&mut s.radars[0]);
        let sim = Simulation::run(&s).unwrap();
        let bias = RadarBias::of(&s.radars[0]);
        let mut n = 0;
        for (a, b) in sim
            .radar_reports
            .iter()
            .zip(&clean.radar_reports)
            .filter(|(a, _)| a.radar == 0)
        {
            assert_eq!(
                (a.aircraft, a.scan),
                (b.aircraft, b.scan),
                "{name}: same detections"
            );
            // the truth is untouched, the measurement moves by exactly the term's effect
            assert_eq!(a.truth, b.truth);
            let dr = a.range_m - a.truth.range_m;
            let dtheta = survfuse::geo::wrap_pi(a.azimuth_rad - a.truth.azimuth_rad);
            let (sa, ca) = a.truth.azimuth_rad.sin_cos();
            let expected_dr = bias.range_bias_m + bias.range_gain * a.truth.range_m;
            let expected_dtheta = bias.azimuth_bias_rad
                + bias.eccentricity_sin_rad * sa
                + bias.eccentricity_cos_rad * ca;
            assert!(
                (dr - expected_dr).abs() < 1e-6,
                "{name}: Δρ {dr} vs {expected_dr}"
            );
            assert!(
                (dtheta - expected_dtheta).abs() < 1e-12,
                "{name}: Δθ {dtheta} vs {expected_dtheta}"
            );
            assert!(
                (a.t_report_s - a.t_detect_s - bias.time_offset_s).abs() < 1e-9,
                "{name}: time"
            );
            n += 1;
        }
        assert!(n > 50, "{name}: {n} reports");
    }
}

#[test]
fn noise_and_latency_match_the_configuration() {
    let s = Scenario::load("thesis").unwrap();
    let mut range_res: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    let mut az_res: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    let mut gnss = Vec::new();
    let (mut sxy, mut sxx) = (0.0, 0.0);
    let mut n_adsb = 0usize;
    // two seeds so that the slower radar also has ≥ 10⁴ reports
    for seed in [s.seed, s.seed + 1] {
        let mut s = s.clone();
        s.seed = seed;
        let sim = Simulation::run(&s).unwrap();
        for r in &sim.radar_reports {
            let b = RadarBias::of(&s.radars[r.radar]);
            range_res
                .entry(r.radar)
                .or_default()
                .push(r.range_m - b.apply_range(r.truth.range_m));
            az_res
                .entry(r.radar)
                .or_default()
                .push(survfuse::geo::wrap_pi(
                    r.azimuth_rad - b.apply_azimuth(r.truth.azimuth_rad),
                ));
        }
        for r in &sim.adsb_reports {
            let a = &sim.aircraft[r.aircraft];
            // GNSS error: reported minus the truth at t − UL
            let at_tp = a.trajectory.state(r.t_position_s).unwrap();
            gnss.push(r.plane.x_m - at_tp.position.x_m);
            gnss.push(r.plane.y_m - at_tp.position.y_m);
            // latency: reported minus the truth at the stamp, along track
            let now = a.trajectory.state(r.t_report_s).unwrap();
            let (dx, dy) = (
                r.plane.x_m - now.position.x_m,
                r.plane.y_m - now.position.y_m,
            );
            let along = (dx * now.vx_mps + dy * now.vy_mps) / now.speed_mps();
            let expected = -now.speed_mps() * a.latency_s;
            sxy += along * expected;
            sxx += expected * expected;
            n_adsb += 1;
        }
    }
    let sd = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    for (i, r) in s.radars.iter().enumerate() {
        let (rr, aa) = (&range_res[&i], &az_res[&i]);
        assert!(rr.len() >= 10_000, "radar {}: {} reports", r.name, rr.len());
        let (sr, sa) = (sd(rr), sd(aa).to_degrees());
        assert!(
            (sr / r.sigma_range_m - 1.0).abs() < 0.05,
            "radar {} σρ {sr} vs {}",
            r.name,
            r.sigma_range_m
        );
        assert!(
            (sa / r.sigma_azimuth_deg - 1.0).abs() < 0.05,
            "radar {} σθ {sa}° vs {}°",
            r.name,
            r.sigma_azimuth_deg
        );
        eprintln!(
            "radar {}: n {}, σρ {sr:.2} m (set {}), σθ {sa:.4}° (set {})",
            r.name,
            rr.len(),
            r.sigma_range_m,
            r.sigma_azimuth_deg
        );
    }
    let sg = sd(&gnss);
    assert!((sg / s.adsb.gnss_sigma_m - 1.0).abs() < 0.05, "GNSS σ {sg}");
    let slope = sxy / sxx;
    assert!(n_adsb >= 10_000);
    assert!(
        (slope - 1.0).abs() < 0.05,
        "along-track offset / (−v·UL) = {slope}"
    );
    eprintln!(
        "ADS-B: n {n_adsb}, GNSS σ {sg:.3} m (set {}), along-track shift / (−v·UL) = {slope:.4}",
        s.adsb.gnss_sigma_m
    );
}

#[test]
fn written_asterix_decodes_to_the_truth() {
    let mut s = Scenario::load("smoke").unwrap();
    s.traffic.aircraft.push(far_aircraft(0.3));
    let sim = Simulation::run(&s).unwrap();
    let bytes = sim.raw_bytes();
    let mut decoder = Decoder::default();
    let mut records = Vec::new();
    decoder.decode(
        &bytes,
        0,
        |r| records.push(r.record.clone()),
        |e| panic!("{e}"),
    );
    let mut radar_iter: BTreeMap<(u8, u8), std::vec::IntoIter<&survfuse::sim::radar::RadarReport>> =
        BTreeMap::new();
    for (i, cfg) in s.radars.iter().enumerate() {
        let v: Vec<_> = sim.radar_reports.iter().filter(|r| r.radar == i).collect();
        radar_iter.insert((cfg.sac, cfg.sic), v.into_iter());
    }
    let mut adsb_iter = sim.adsb_reports.iter();
    let (mut n48, mut n21, mut n34, mut n_bds) = (0, 0, 0, 0);
    let rho_lsb = survfuse::asterix::cat048::RHO_LSB_M;
    let theta_lsb = survfuse::asterix::cat048::THETA_LSB_RAD;
    for rec in &records {
        match rec {
            Record::Cat048(r) => {
                let id = r.i010.unwrap();
                let sim_r = radar_iter
                    .get_mut(&(id.sac, id.sic))
                    .unwrap()
                    .next()
                    .unwrap();
                let a = &sim.aircraft[sim_r.aircraft];
                let p = r.i040.unwrap();
                assert!((p.rho_m - sim_r.range_m).abs() <= rho_lsb / 2.0 + 1e-9);
                assert!(
                    survfuse::geo::wrap_pi(p.theta_rad - sim_r.azimuth_rad).abs()
                        <= theta_lsb / 2.0 + 1e-12
                );
                assert!(
                    (r.i140.unwrap().time_of_day_s - sim_r.t_report_s).abs() <= 1.0 / 256.0 + 1e-9
                );
                assert_eq!(r.i220.map(|x| x.0), a.address);
                assert_eq!(r.i070.unwrap().mode_3a.0, a.mode_3a);
                assert!(
                    (r.i090.unwrap().pressure_altitude_m - sim_r.height_m).abs()
                        <= 7.62 / 2.0 + 1e-9
                );
                // BDS 5,0 of every EHS aircraft, within half an LSB of what the radar read
                let bds = r
                    .i250
                    .as_ref()
                    .and_then(|b| b.0.iter().find_map(|x| x.track_and_turn()));
                assert_eq!(bds.is_some(), a.ehs, "EHS of aircraft {}", sim_r.aircraft);
                if let (Some(got), Some(want)) = (bds, sim_r.track_and_turn) {
                    let d = |a: Option<f64>, b: Option<f64>| (a.unwrap() - b.unwrap()).abs();
                    let kt = 1852.0 / 3600.0;
                    assert!(d(got.ground_speed_mps, want.ground_speed_mps) <= kt + 1e-9);
                    assert!(
                        survfuse::geo::wrap_pi(got.track_rad.unwrap() - want.track_rad.unwrap())
                            .abs()
                            .to_degrees()
                            <= 90.0 / 1024.0 + 1e-9
                    );
                    assert!(
                        d(got.track_rate_rad_s, want.track_rate_rad_s).to_degrees()
                            <= 4.0 / 256.0 + 1e-9
                    );
                    assert!(d(got.roll_rad, want.roll_rad).to_degrees() <= 45.0 / 512.0 + 1e-9);
                    n_bds += 1;
                }
                n48 += 1;
            }
            Record::Cat021(r) => {
                let sim_r = adsb_iter.next().unwrap();
                let a = &sim.aircraft[sim_r.aircraft];
                assert_eq!(r.i080.map(|x| x.0), a.address);
                // stamps are on the 1/128 s grid: exact
                assert_eq!(r.i071.unwrap().time_of_day_s, sim_r.t_report_s);
                let (lat, lon, lsb) = match (r.i130, r.i131) {
                    (Some(p), None) => (
                        p.latitude_deg,
                        p.longitude_deg,
                        survfuse::asterix::cat021::POSITION_LSB_DEG,
                    ),
                    (None, Some(p)) => (
                        p.latitude_deg,
                        p.longitude_deg,
                        survfuse::asterix::cat021::HIGH_RES_POSITION_LSB_DEG,
                    ),
                    other => panic!("position items {other:?}"),
                };
                assert!((lat - sim_r.position.lat_deg()).abs() <= lsb / 2.0 + 1e-12);
                assert!((lon - sim_r.position.lon_deg()).abs() <= lsb / 2.0 + 1e-12);
                assert_eq!(r.i170.map(|c| c.trimmed()), a.callsign.clone());
                n21 += 1;
            }
            Record::Cat034(r) => {
                let p = r.i120.unwrap();
                let id = r.i010.unwrap();
                let cfg = s
                    .radars
                    .iter()
                    .find(|c| (c.sac, c.sic) == (id.sac, id.sic))
                    .unwrap();
                assert!(
                    (p.latitude_deg - cfg.lat_deg).abs() < 2.2e-5
                        && (p.longitude_deg - cfg.lon_deg).abs() < 2.2e-5
                );
                n34 += 1;
            }
            other => panic!("unexpected CAT{:03}", other.category()),
        }
    }
    assert_eq!(n48, sim.radar_reports.len());
    assert_eq!(n21, sim.adsb_reports.len());
    assert_eq!(n34, sim.north_markers.len());
    assert!(n_bds > 0, "no BDS 5,0 written");
}

/// Without navigation noise, the BDS 5,0 an EHS radar reads is the aircraft's state between
/// the avionics delay and that plus the refresh interval before the detection: in a 3 °/s
/// turn its track lags the truth by 0.2–1.5 s of turn, on a straight leg it is the truth.
#[test]
fn ehs_registers_are_the_aircraft_state_a_little_earlier() {
    let mut s = quiet(Scenario::load("smoke").unwrap());
    s.ehs.ground_speed_sigma_mps = 0.0;
    s.ehs.track_sigma_deg = 0.0;
    s.ehs.track_rate_sigma_deg_s = 0.0;
    s.ehs.roll_sigma_deg = 0.0;
    s.traffic.aircraft.push(far_aircraft(0.0));
    let sim = Simulation::run(&s).unwrap();
    let k = sim.aircraft.len() - 1;
    let a = &sim.aircraft[k];
    let plane = s.plane();
    let (lo, hi) = (s.ehs.delay_s, s.ehs.delay_s + s.ehs.refresh_s);
    let (mut straight, mut turning, mut ages) = (0, 0, Vec::new());
    for r in sim.radar_reports.iter().filter(|r| r.aircraft == k) {
        let t = r
            .track_and_turn
            .expect("an EHS aircraft seen by an EHS radar");
        let st = a.trajectory.state(r.t_detect_s).unwrap();
        let Some(before) = a.trajectory.state(r.t_detect_s - hi) else {
            continue;
        };
        let rate = t.track_rate_rad_s.unwrap();
        if st.turn_rate_rad_s == 0.0 && before.turn_rate_rad_s == 0.0 {
            assert_eq!(rate, 0.0);
            assert!((t.ground_speed_mps.unwrap() - 240.0).abs() < 0.5);
            straight += 1;
        } else if st.turn_rate_rad_s != 0.0 && before.turn_rate_rad_s != 0.0 {
            assert!((rate - 3f64.to_radians()).abs() < 1e-12);
            // the register's ground vector in the plane, against the truth's track there
            let v = survfuse::stream::correct::plane_velocity(
                &plane,
                &st.position,
                st.height_m,
                t.ground_speed_mps.unwrap(),
                t.track_rad.unwrap(),
            );
            let lag = (st.track_rad - v[0].atan2(v[1])).rem_euclid(std::f64::consts::TAU);
            // (the plane's grid convergence changes by under 0.01° over the age)
            let age = lag / rate;
            assert!(
                age > lo - 0.05 && age < hi + 0.05,
                "register {age:.2} s old (expected {lo}–{hi} s)"
            );
            ages.push(age);
            turning += 1;
        }
    }
    assert!(
        straight > 10 && turning >= 3,
        "{straight} straight, {turning} turning"
    );
    eprintln!("{straight} registers on straight legs, {turning} in the turn, ages {ages:.2?} s");
}

/// An aircraft flying straight over R1 at FL390: the radar makes no plot in its cone of
/// silence, counts the beam crossings it skipped there, and every plot it does make can be
/// placed (none rejected for a slant range shorter than the height above the radar).
#[test]
fn no_plot_in_a_radars_cone_of_silence_and_every_plot_placeable() {
    let mut s = Scenario::load("smoke").unwrap();
    s.traffic.random = None;
    let over = s.plane().project(&s.radars[0].position());
    let mut a = far_aircraft(0.0);
    a.plan.start = PlanePoint {
        x_m: over.x_m,
        y_m: over.y_m - 60_000.0,
    };
    a.plan.heading_deg = 0.0;
    a.plan.legs = vec![Leg::Straight { duration_s: 400.0 }];
    s.traffic.aircraft = vec![a];
    let sim = Simulation::run(&s).unwrap();
    // 11.9 km above the antenna at 240 m/s: above 45° for 2 × 11.3 km, about 94 s, some 19
    // scans of R1
    assert!(
        (15..=22).contains(&sim.cone_of_silence),
        "{}",
        sim.cone_of_silence
    );
    let max = s.radars[0].max_elevation_deg.to_radians();
    assert!(
        sim.radar_reports
            .iter()
            .all(|r| r.truth.elevation_rad <= max)
    );
    assert!(
        sim.radar_reports.iter().any(|r| r.radar == 0),
        "R1 still sees the aircraft outside the cone"
    );
    let mut b =
        survfuse::report::ReportBuilder::new(survfuse::report::ReportOptions::for_plane(s.plane()));
    let mut n = 0;
    for d in &sim.datagrams {
        b.push_datagram(&d.bytes, |_| n += 1);
    }
    b.finish(|_| n += 1);
    assert_eq!(n, sim.radar_reports.len() + sim.adsb_reports.len());
    let rejected: Vec<_> = b
        .rejected
        .iter()
        .filter(|(k, _)| !k.is_not_a_report())
        .collect();
    assert!(rejected.is_empty(), "{rejected:?}");

    // without the cone the same flight makes plots no geometry can place
    s.radars[0].max_elevation_deg = 90.0;
    let all = Simulation::run(&s).unwrap();
    assert_eq!(all.cone_of_silence, 0);
    assert!(all.radar_reports.len() > sim.radar_reports.len());
}

#[test]
fn same_seed_same_bytes() {
    let s = Scenario::load("smoke").unwrap();
    let (d1, d2) = (common::scratch("sim-det-1"), common::scratch("sim-det-2"));
    Simulation::run(&s).unwrap().write(&d1).unwrap();
    Simulation::run(&s).unwrap().write(&d2).unwrap();
    for f in SIM_FILES {
        assert_eq!(
            std::fs::read(d1.join(f)).unwrap(),
            std::fs::read(d2.join(f)).unwrap(),
            "{f}"
        );
    }
    let mut other = s.clone();
    other.seed += 1;
    let d3 = common::scratch("sim-det-3");
    Simulation::run(&other).unwrap().write(&d3).unwrap();
    assert_ne!(
        std::fs::read(d1.join("asterix.ast")).unwrap(),
        std::fs::read(d3.join("asterix.ast")).unwrap()
    );
}

#[test]
fn cli_writes_the_files_and_rejects_bad_scenarios() {
    let dir = common::scratch("sim-cli");
    let sim = common::simulate(&dir, "turn");
    for f in SIM_FILES {
        assert!(sim.join(f).is_file(), "{f}");
    }
    let truth = survfuse::sim::truth::Truth::load(&sim.join("truth.jsonl")).unwrap();
    // one ADS-B aircraft with the turn, forty radar-only ones for the radar biases
    assert_eq!(truth.aircraft.len(), 41);
    assert_eq!(truth.aircraft.iter().filter(|a| a.info.adsb).count(), 1);
    assert_eq!(truth.radars.len(), 2);
    let bad = dir.join("bad.yaml");
    std::fs::write(&bad, "name: x\nseed: 1\nradars: 3\n").unwrap();
    let out = std::process::Command::new(common::bin())
        .args(["simulate", "--scenario"])
        .arg(&bad)
        .arg("--out")
        .arg(dir.join("x"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.yaml"), "{err}");
}
