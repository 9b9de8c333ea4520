//! The aircraft of a scenario: the explicit flight plans resolved into trajectories, and the
//! random traffic generator's.

use rand::RngExt;
use survfuse_asterix::item::Mode3ACode;

use crate::geo::PlanePoint;

use super::noise::stream;
use super::scenario::{PositionItem, RandomTraffic, Scenario, ScenarioError};
use super::trajectory::{FlightPlan, Leg, Trajectory};

impl Scenario {
    /// The aircraft: the explicit ones, then the generated ones, with their trajectories.
    pub fn aircraft(&self) -> Result<Vec<Aircraft>, ScenarioError> {
        let mut out = Vec::new();
        for (i, a) in self.traffic.aircraft.iter().enumerate() {
            let trajectory = Trajectory::from_plan(&a.plan, self.start_s()).map_err(|e| {
                ScenarioError::Invalid {
                    path: self.name.clone(),
                    what: format!("aircraft {i}"),
                    reason: e.to_string(),
                }
            })?;
            let address = a
                .address
                .as_deref()
                .and_then(|s| u32::from_str_radix(s, 16).ok());
            out.push(Aircraft {
                index: i,
                address,
                callsign: a.callsign.clone(),
                mode_3a: Mode3ACode::from_octal(&a.mode_3a).map_or(0, |c| c.0),
                adsb: a.adsb && address.is_some(),
                ehs: a.ehs && address.is_some(),
                latency_s: a.latency_s,
                nacp: a.nacp,
                position_item: a.position_item,
                plan: a.plan.clone(),
                trajectory,
            });
        }
        if let Some(r) = &self.traffic.random {
            generate(self, r, &mut out)?;
        }
        Ok(out)
    }
}

/// A resolved aircraft.
#[derive(Debug, Clone, PartialEq)]
pub struct Aircraft {
    /// Index in the scenario.
    pub index: usize,
    /// Mode S address (None: Mode A/C only).
    pub address: Option<u32>,
    /// Callsign.
    pub callsign: Option<String>,
    /// Mode 3/A code (12 bits).
    pub mode_3a: u16,
    /// Transmits ADS-B.
    pub adsb: bool,
    /// Answers EHS radars with BDS 5,0.
    pub ehs: bool,
    /// Uncompensated latency, s.
    pub latency_s: f64,
    /// Reported NACp.
    pub nacp: u8,
    /// Position item of its reports.
    pub position_item: PositionItem,
    /// The plan.
    pub plan: FlightPlan,
    /// The trajectory.
    pub trajectory: Trajectory,
}

const AIRLINES: &[&str] = &[
    "AFR", "DLH", "BAW", "IBE", "KLM", "SWR", "EZY", "RYR", "AUA", "TAP", "SAS", "VLG",
];

fn generate(s: &Scenario, r: &RandomTraffic, out: &mut Vec<Aircraft>) -> Result<(), ScenarioError> {
    let mut rng = stream(s.seed, "traffic");
    let mut used_addresses: std::collections::BTreeSet<u32> =
        out.iter().filter_map(|a| a.address).collect();
    // Mode 3/A codes: unique while there are enough (3 072 in 1000..6777 octal); past that a
    // code is reused once its previous holder has been gone long enough for no track or
    // association to confuse the two (a busy FIR over hours has more aircraft than codes).
    let mut used_codes: std::collections::BTreeSet<u16> = out.iter().map(|a| a.mode_3a).collect();
    let mut code_busy: std::collections::BTreeMap<u16, Vec<(f64, f64)>> = out
        .iter()
        .map(|a| (a.mode_3a, vec![(f64::NEG_INFINITY, f64::INFINITY)]))
        .collect();
    const CODES: usize = 0o7000 - 0o1000;
    const CODE_REUSE_GAP_S: f64 = 1800.0;
    let deg = |a: f64, b: f64, rng: &mut rand_chacha::ChaCha8Rng| {
        if b > a { rng.random_range(a..b) } else { a }
    };
    for k in 0..r.count {
        let mut found = None;
        for _attempt in 0..2000 {
            let v = deg(r.speed_min_mps, r.speed_max_mps, &mut rng);
            let length = deg(r.length_min_m, r.length_max_m, &mut rng);
            let fl = (deg(r.flight_level_min, r.flight_level_max, &mut rng) / 10.0).round() * 10.0;
            let n_turns = rng.random_range(r.turns_min..=r.turns_max);
            let mut turns = Vec::new();
            let mut turn_len = 0.0;
            for _ in 0..n_turns {
                let sharp = rng.random_bool(r.sharp_fraction.clamp(0.0, 1.0));
                let (rate, angle) = if sharp {
                    (
                        r.sharp_rate_deg_s,
                        deg(r.sharp_angle_min_deg, r.sharp_angle_max_deg, &mut rng),
                    )
                } else {
                    (
                        deg(r.gentle_rate_min_deg_s, r.gentle_rate_max_deg_s, &mut rng),
                        deg(r.gentle_angle_min_deg, r.gentle_angle_max_deg, &mut rng),
                    )
                };
                let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                turn_len += v * angle / rate;
                turns.push(Leg::Turn {
                    angle_deg: sign * angle,
                    rate_deg_s: Some(rate),
                    bank_deg: None,
                });
            }
            let straight_total = (length - turn_len) / v;
            let n_straight = n_turns + 1;
            if straight_total < r.straight_min_s * n_straight as f64 {
                continue;
            }
            // split the straight time: each at least straight_min_s, the rest at random
            let spare = straight_total - r.straight_min_s * n_straight as f64;
            let weights: Vec<f64> = (0..n_straight)
                .map(|_| rng.random_range(0.2..1.0))
                .collect();
            let wsum: f64 = weights.iter().sum();
            let mut legs = Vec::new();
            for (i, w) in weights.iter().enumerate() {
                legs.push(Leg::Straight {
                    duration_s: r.straight_min_s + spare * w / wsum,
                });
                if let Some(t) = turns.get(i) {
                    legs.push(t.clone());
                }
            }
            let duration = length / v;
            if duration > s.duration_s {
                continue;
            }
            let start_s = deg(0.0, s.duration_s - duration, &mut rng);
            let a = rng.random_range(0.0..std::f64::consts::TAU);
            let rad = r.radius_m * rng.random::<f64>().sqrt();
            let start = PlanePoint {
                x_m: r.centre.x_m + rad * a.sin(),
                y_m: r.centre.y_m + rad * a.cos(),
            };
            let plan = FlightPlan {
                start_s,
                start,
                heading_deg: deg(0.0, 360.0, &mut rng),
                speed_mps: v,
                flight_level: fl,
                legs,
            };
            let Ok(trajectory) = Trajectory::from_plan(&plan, s.start_s()) else {
                continue;
            };
            let inside = (0..=200).all(|i| {
                let t = trajectory.start_s()
                    + (trajectory.end_s() - trajectory.start_s()) * f64::from(i) / 200.0;
                trajectory.state(t).is_some_and(|st| {
                    (st.position.x_m - r.centre.x_m).hypot(st.position.y_m - r.centre.y_m)
                        <= r.radius_m
                })
            });
            if inside {
                found = Some((plan, trajectory));
                break;
            }
        }
        let Some((plan, trajectory)) = found else {
            return Err(ScenarioError::Invalid {
                path: s.name.clone(),
                what: format!("traffic.random aircraft {k}"),
                reason: "no trajectory of the requested length fits in the disc; enlarge radius_m or shorten the trajectories".into(),
            });
        };
        let mode_ac = rng.random_bool(r.mode_ac_only_fraction.clamp(0.0, 1.0));
        let address = if mode_ac {
            None
        } else {
            loop {
                let a = rng.random_range(0x30_0000u32..0x4F_FFFF);
                if used_addresses.insert(a) {
                    break Some(a);
                }
            }
        };
        let (t0, t1) = (trajectory.start_s(), trajectory.end_s());
        let mode_3a = if used_codes.len() < CODES {
            loop {
                let c = rng.random_range(0o1000u16..0o7000);
                if used_codes.insert(c) {
                    break c;
                }
            }
        } else {
            let free = |c: &u16| {
                code_busy.get(c).is_none_or(|v| {
                    v.iter()
                        .all(|&(a, b)| t1 + CODE_REUSE_GAP_S < a || b + CODE_REUSE_GAP_S < t0)
                })
            };
            let mut pick = None;
            for _ in 0..20 * CODES {
                let c = rng.random_range(0o1000u16..0o7000);
                if free(&c) {
                    pick = Some(c);
                    break;
                }
            }
            pick.ok_or_else(|| ScenarioError::Invalid {
                path: s.name.clone(),
                what: format!("traffic.random aircraft {k}"),
                reason: format!(
                    "no Mode 3/A code is free for {:.0} s around its flight: more than {CODES} aircraft airborne at once",
                    CODE_REUSE_GAP_S
                ),
            })?
        };
        code_busy.entry(mode_3a).or_default().push((t0, t1));
        let adsb = address.is_some() && !rng.random_bool(r.without_adsb_fraction.clamp(0.0, 1.0));
        let callsign = address.map(|_| {
            format!(
                "{}{}",
                AIRLINES[rng.random_range(0..AIRLINES.len())],
                rng.random_range(100..9999)
            )
        });
        let latency_s = deg(r.latency_min_s, r.latency_max_s, &mut rng);
        let nacp = r.nacp_values[rng.random_range(0..r.nacp_values.len())];
        let position_item = if rng.random_bool(r.i130_fraction.clamp(0.0, 1.0)) {
            PositionItem::I130
        } else {
            PositionItem::I131
        };
        // its own stream: the traffic's draws stay those of scenarios made before EHS
        let ehs = address.is_some()
            && !stream(s.seed, &format!("ehs/{}", out.len()))
                .random_bool(r.without_ehs_fraction.clamp(0.0, 1.0));
        out.push(Aircraft {
            index: out.len(),
            address,
            callsign,
            mode_3a,
            adsb,
            ehs,
            latency_s: (latency_s * 1000.0).round() / 1000.0,
            nacp,
            position_item,
            plan,
            trajectory,
        });
    }
    Ok(())
}
