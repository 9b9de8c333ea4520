//! Estimators: velocity and track angle, radar noise, radar biases, ADS-B error models,
//! uncompensated latency, reference trajectories.
pub mod adsb;
pub mod alphabeta;
pub mod bias;
pub mod cv;
pub mod kalman;
pub mod latency;
pub mod noise;
pub mod reference;
