//! The six radar bias terms of the thesis' eq. 3.5, their names and the scale the filters
//! keep them in.

/// Names of the six radar terms, in state order (SI units in the name).
pub const RADAR_TERMS: [&str; 6] = [
    "range_bias_m",
    "range_gain",
    "azimuth_bias_rad",
    "eccentricity_sin_rad",
    "eccentricity_cos_rad",
    "time_offset_s",
];
/// A radar bias term (thesis eq. 3.5), named with its SI unit.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub enum BiasTerm {
    /// Range bias, m.
    #[serde(rename = "range_bias_m")]
    RangeBias,
    /// Range gain (dimensionless).
    #[serde(rename = "range_gain")]
    RangeGain,
    /// Azimuth bias, rad.
    #[serde(rename = "azimuth_bias_rad")]
    AzimuthBias,
    /// Eccentricity, the sin θ term, rad.
    #[serde(rename = "eccentricity_sin_rad")]
    EccentricitySin,
    /// Eccentricity, the cos θ term, rad.
    #[serde(rename = "eccentricity_cos_rad")]
    EccentricityCos,
    /// Time offset, s.
    #[serde(rename = "time_offset_s")]
    TimeOffset,
}

impl BiasTerm {
    /// The six, in the order of the state ([`RADAR_TERMS`]).
    pub const ALL: [BiasTerm; 6] = [
        BiasTerm::RangeBias,
        BiasTerm::RangeGain,
        BiasTerm::AzimuthBias,
        BiasTerm::EccentricitySin,
        BiasTerm::EccentricityCos,
        BiasTerm::TimeOffset,
    ];

    /// Its index in a radar's block of six.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Its name, with the unit ([`RADAR_TERMS`]).
    pub fn name(self) -> &'static str {
        RADAR_TERMS[self.index()]
    }
}

display_by_name!(BiasTerm);

/// SI value = internal value × SCALE.
pub const RADAR_SCALE: [f64; 6] = [1.0, 1e-6, 1e-3, 1e-3, 1e-3, 1e-3];
/// Index of the time offset term.
pub const TIME_TERM: usize = 5;
