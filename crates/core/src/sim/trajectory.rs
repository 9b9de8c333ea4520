//! Truth trajectories: straight legs, coordinated turns and climbs/descents, defined in the
//! system plane and evaluated analytically at any time (no sampling error).
//!
//! A leg starts at (x0, y0), track angle ψ0 (from north, clockwise), speed v, height h0 and
//! vertical rate ḣ. In a turn of rate ω (positive clockwise):
//! ψ(t) = ψ0 + ωt, x(t) = x0 − (v/ω)(cos ψ(t) − cos ψ0), y(t) = y0 + (v/ω)(sin ψ(t) − sin ψ0);
//! on a straight leg x = x0 + v t sin ψ0, y = y0 + v t cos ψ0. A coordinated turn of bank φ
//! has ω = g·tan φ / v.
//!
//! Straight legs are straight in the system plane (the frame the estimators work in), so a
//! constant-velocity model is exact there; the plane speed differs from the ground speed by
//! the projection's scale factor (≈ 2.5e-4 at 200 km), which the simulator accounts for when
//! it reports speeds.

use serde::{Deserialize, Serialize};

use crate::geo::{PlanePoint, wrap_two_pi};

/// Standard gravity, m/s².
pub const G_MPS2: f64 = 9.806_65;

/// The truth state of an aircraft at one time.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct State {
    /// Time, seconds since midnight of the scenario date.
    pub t_s: f64,
    /// Position in the system plane.
    pub position: PlanePoint,
    /// Plane velocity east, m/s.
    pub vx_mps: f64,
    /// Plane velocity north, m/s.
    pub vy_mps: f64,
    /// Height above the ellipsoid (= pressure altitude in the simulation), m.
    pub height_m: f64,
    /// Vertical rate, m/s.
    pub vertical_rate_mps: f64,
    /// Track angle from north, clockwise, in `[0, 2π)`.
    pub track_rad: f64,
    /// Turn rate, rad/s, positive clockwise.
    pub turn_rate_rad_s: f64,
}

impl State {
    /// Plane speed.
    pub fn speed_mps(&self) -> f64 {
        self.vx_mps.hypot(self.vy_mps)
    }
}

/// One analytic piece of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Piece {
    /// Start time (s since midnight).
    pub t0_s: f64,
    /// End time.
    pub t1_s: f64,
    /// Start position.
    pub x0_m: f64,
    /// Start position.
    pub y0_m: f64,
    /// Start track angle.
    pub psi0_rad: f64,
    /// Speed (plane).
    pub speed_mps: f64,
    /// Turn rate (0 on straight legs).
    pub omega_rad_s: f64,
    /// Start height.
    pub h0_m: f64,
    /// Vertical rate.
    pub vz_mps: f64,
}

impl Piece {
    fn state(&self, t: f64) -> State {
        let dt = t - self.t0_s;
        let psi = self.psi0_rad + self.omega_rad_s * dt;
        let v = self.speed_mps;
        let (x, y) = if self.omega_rad_s.abs() < 1e-12 {
            (
                self.x0_m + v * dt * psi.sin(),
                self.y0_m + v * dt * psi.cos(),
            )
        } else {
            let r = v / self.omega_rad_s;
            (
                self.x0_m - r * (psi.cos() - self.psi0_rad.cos()),
                self.y0_m + r * (psi.sin() - self.psi0_rad.sin()),
            )
        };
        State {
            t_s: t,
            position: PlanePoint { x_m: x, y_m: y },
            vx_mps: v * psi.sin(),
            vy_mps: v * psi.cos(),
            height_m: self.h0_m + self.vz_mps * dt,
            vertical_rate_mps: self.vz_mps,
            track_rad: wrap_two_pi(psi),
            turn_rate_rad_s: self.omega_rad_s,
        }
    }
}

/// A leg of a flight plan. In YAML: `{leg: straight, duration_s: 300}`,
/// `{leg: turn, angle_deg: 90, rate_deg_s: 3}` (or `bank_deg: 25`),
/// `{leg: climb, to_flight_level: 370, rate_mps: 10}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "leg", rename_all = "snake_case", deny_unknown_fields)]
pub enum Leg {
    /// Straight and level for a duration.
    Straight {
        /// Duration, s.
        duration_s: f64,
    },
    /// A coordinated turn by `angle_deg` (positive right/clockwise) at a given rate or bank.
    Turn {
        /// Heading change, degrees, positive clockwise.
        angle_deg: f64,
        /// Turn rate magnitude, degrees per second.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rate_deg_s: Option<f64>,
        /// Bank angle magnitude, degrees (used if `rate_deg_s` is absent).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        bank_deg: Option<f64>,
    },
    /// A straight climb or descent to a flight level at a vertical rate.
    Climb {
        /// Target flight level.
        to_flight_level: f64,
        /// Vertical rate magnitude, m/s.
        rate_mps: f64,
    },
}

/// Where and how a flight starts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlightPlan {
    /// Start time, seconds after the scenario start.
    pub start_s: f64,
    /// Start position in the system plane.
    pub start: PlanePoint,
    /// Initial track angle, degrees from north, clockwise.
    pub heading_deg: f64,
    /// Plane speed, m/s.
    pub speed_mps: f64,
    /// Initial flight level (hundreds of feet; height = FL × 30.48 m).
    pub flight_level: f64,
    /// The legs, flown in order.
    pub legs: Vec<Leg>,
}

/// Why a flight plan cannot be flown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// A value is not finite or out of range.
    #[error("leg {leg}: {reason}")]
    BadLeg {
        /// Leg index.
        leg: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// The plan itself is invalid.
    #[error("{0}")]
    Bad(&'static str),
}

/// An analytic trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// The pieces, contiguous in time.
    pub pieces: Vec<Piece>,
}

impl Trajectory {
    /// Builds the trajectory of `plan`, with `t_origin_s` the scenario start (seconds since
    /// midnight).
    pub fn from_plan(plan: &FlightPlan, t_origin_s: f64) -> Result<Self, PlanError> {
        let ok = |v: f64| v.is_finite();
        if !(ok(plan.start_s)
            && ok(plan.start.x_m)
            && ok(plan.start.y_m)
            && ok(plan.heading_deg)
            && ok(plan.flight_level))
        {
            return Err(PlanError::Bad("start values must be finite"));
        }
        if !(plan.speed_mps.is_finite() && plan.speed_mps > 1.0) {
            return Err(PlanError::Bad("speed must be above 1 m/s"));
        }
        let mut t = t_origin_s + plan.start_s;
        let (mut x, mut y) = (plan.start.x_m, plan.start.y_m);
        let mut psi = plan.heading_deg.to_radians();
        let mut h = plan.flight_level * survfuse_asterix::item::FL_M;
        let v = plan.speed_mps;
        let mut pieces = Vec::new();
        for (i, leg) in plan.legs.iter().enumerate() {
            let bad = |reason| PlanError::BadLeg { leg: i, reason };
            let (dur, omega, vz) = match *leg {
                Leg::Straight { duration_s } => {
                    if !(duration_s.is_finite() && duration_s > 0.0) {
                        return Err(bad("duration must be positive"));
                    }
                    (duration_s, 0.0, 0.0)
                }
                Leg::Turn {
                    angle_deg,
                    rate_deg_s,
                    bank_deg,
                } => {
                    let rate = match (rate_deg_s, bank_deg) {
                        (Some(r), _) => r.to_radians(),
                        (None, Some(b)) => G_MPS2 * b.to_radians().tan() / v,
                        (None, None) => return Err(bad("a turn needs rate_deg_s or bank_deg")),
                    };
                    if !(rate.is_finite()
                        && rate > 0.0
                        && angle_deg.is_finite()
                        && angle_deg != 0.0)
                    {
                        return Err(bad("turn rate must be positive and the angle non-zero"));
                    }
                    let angle = angle_deg.to_radians();
                    (angle.abs() / rate, rate * angle.signum(), 0.0)
                }
                Leg::Climb {
                    to_flight_level,
                    rate_mps,
                } => {
                    let dh = to_flight_level * survfuse_asterix::item::FL_M - h;
                    if !(rate_mps.is_finite() && rate_mps > 0.0 && dh.is_finite() && dh != 0.0) {
                        return Err(bad("a climb needs a positive rate and a different level"));
                    }
                    (dh.abs() / rate_mps, 0.0, rate_mps * dh.signum())
                }
            };
            let piece = Piece {
                t0_s: t,
                t1_s: t + dur,
                x0_m: x,
                y0_m: y,
                psi0_rad: psi,
                speed_mps: v,
                omega_rad_s: omega,
                h0_m: h,
                vz_mps: vz,
            };
            let end = piece.state(piece.t1_s);
            pieces.push(piece);
            t += dur;
            x = end.position.x_m;
            y = end.position.y_m;
            psi += omega * dur;
            h = end.height_m;
        }
        if pieces.is_empty() {
            return Err(PlanError::Bad("a flight plan needs at least one leg"));
        }
        Ok(Trajectory { pieces })
    }

    /// First time of the trajectory.
    pub fn start_s(&self) -> f64 {
        self.pieces.first().map_or(0.0, |p| p.t0_s)
    }

    /// Last time of the trajectory.
    pub fn end_s(&self) -> f64 {
        self.pieces.last().map_or(0.0, |p| p.t1_s)
    }

    /// The state at `t_s`, or `None` outside the trajectory's time span.
    pub fn state(&self, t_s: f64) -> Option<State> {
        if !(t_s >= self.start_s() && t_s <= self.end_s()) {
            return None;
        }
        // pieces are few; find the last starting at or before t
        let i = self
            .pieces
            .partition_point(|p| p.t0_s <= t_s)
            .saturating_sub(1);
        self.pieces.get(i).map(|p| p.state(t_s))
    }

    /// Total path length in the plane.
    pub fn length_m(&self) -> f64 {
        self.pieces
            .iter()
            .map(|p| p.speed_mps * (p.t1_s - p.t0_s))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(legs: Vec<Leg>) -> FlightPlan {
        FlightPlan {
            start_s: 0.0,
            start: PlanePoint { x_m: 0.0, y_m: 0.0 },
            heading_deg: 90.0,
            speed_mps: 200.0,
            flight_level: 350.0,
            legs,
        }
    }

    #[test]
    fn straight_then_right_turn() {
        let t = Trajectory::from_plan(
            &plan(vec![
                Leg::Straight { duration_s: 100.0 },
                Leg::Turn {
                    angle_deg: 90.0,
                    rate_deg_s: Some(3.0),
                    bank_deg: None,
                },
                Leg::Straight { duration_s: 10.0 },
            ]),
            1000.0,
        )
        .unwrap();
        let s = t.state(1100.0).unwrap();
        assert!((s.position.x_m - 20_000.0).abs() < 1e-6 && s.position.y_m.abs() < 1e-6);
        // after a 90° right turn from east, heading south; radius v/ω
        let r = 200.0 / 3f64.to_radians();
        let s = t.state(1130.0).unwrap();
        assert!(
            (s.position.x_m - (20_000.0 + r)).abs() < 1e-6,
            "{:?}",
            s.position
        );
        assert!((s.position.y_m + r).abs() < 1e-6);
        assert!((s.track_rad - std::f64::consts::PI).abs() < 1e-9);
        assert!((s.speed_mps() - 200.0).abs() < 1e-9);
        let end = t.state(1140.0).unwrap();
        assert!((end.position.y_m + r + 2000.0).abs() < 1e-6);
        assert!(t.state(999.0).is_none() && t.state(1140.1).is_none());
    }

    #[test]
    fn velocity_is_the_derivative_of_position() {
        let t = Trajectory::from_plan(
            &plan(vec![Leg::Turn {
                angle_deg: -120.0,
                rate_deg_s: None,
                bank_deg: Some(25.0),
            }]),
            0.0,
        )
        .unwrap();
        let (a, b) = (t.state(10.0).unwrap(), t.state(10.001).unwrap());
        assert!(((b.position.x_m - a.position.x_m) / 0.001 - a.vx_mps).abs() < 0.02);
        assert!(((b.position.y_m - a.position.y_m) / 0.001 - a.vy_mps).abs() < 0.02);
        assert!(a.turn_rate_rad_s < 0.0);
        // coordinated 25° bank at 200 m/s: ω = g tan φ / v
        assert!(
            (a.turn_rate_rad_s.abs() - G_MPS2 * 25f64.to_radians().tan() / 200.0).abs() < 1e-12
        );
    }

    #[test]
    fn climbs_and_bad_plans() {
        let t = Trajectory::from_plan(
            &plan(vec![Leg::Climb {
                to_flight_level: 370.0,
                rate_mps: 10.0,
            }]),
            0.0,
        )
        .unwrap();
        assert!((t.end_s() - 20.0 * 30.48 / 10.0).abs() < 1e-9);
        assert!((t.state(t.end_s()).unwrap().height_m - 370.0 * 30.48).abs() < 1e-6);
        assert!(Trajectory::from_plan(&plan(vec![]), 0.0).is_err());
        assert!(
            Trajectory::from_plan(
                &plan(vec![Leg::Straight {
                    duration_s: f64::NAN
                }]),
                0.0
            )
            .is_err()
        );
        assert!(
            Trajectory::from_plan(
                &plan(vec![Leg::Turn {
                    angle_deg: 10.0,
                    rate_deg_s: None,
                    bank_deg: None
                }]),
                0.0
            )
            .is_err()
        );
    }
}
