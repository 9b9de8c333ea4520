//! Estimators: velocity and track angle, radar noise, radar biases, ADS-B error models,
//! uncompensated latency, reference trajectories.
//!
//! "The thesis" in these modules is J. J. Mata de la Fuente, *Proof-of-concept of an error
//! model for performance assessment of automatic dependent surveillance systems (ADS)*,
//! bachelor's thesis, Universitat Politècnica de València, 2021; equation numbers (3.26, A.4 …)
//! are its chapter 3 and appendix A.

/// `Display` for enums that have a `name()`: the name, as parameters, messages and
/// results write it (its `FromStr` beside it reads it back).
macro_rules! display_by_name {
    ($($t:ty),+ $(,)?) => {$(
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    )+};
}

pub mod adsb;
pub mod alphabeta;
pub mod bias;
pub mod cv;
pub mod early;
pub mod fleet;
pub mod information;
pub mod joint;
pub mod kalman;
pub mod latency;
pub mod noise;
pub mod provisional;
pub mod reference;
pub mod screen;
pub mod terms;
