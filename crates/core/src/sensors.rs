//! The sensor table: where each sensor (radar or ADS-B ground station) is, keyed by SAC/SIC.
//! JSON form (`sensors.json`, written by `survfuse simulate`, accepted by every command's
//! `--sensors`): a list of `{kind: "radar"|"adsb", sac, sic, lat_deg, lon_deg, height_m}`
//! (plus an optional `name`).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::geo::Geodetic;
use survfuse_asterix::item::DataSourceId;

/// Kind of sensor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SensorKind {
    /// A (Mode S / SSR / PSR) radar reporting CAT048.
    Radar,
    /// An ADS-B ground station reporting CAT021.
    Adsb,
}

/// One sensor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorInfo {
    /// Kind.
    pub kind: SensorKind,
    /// System area code.
    pub sac: u8,
    /// System identification code.
    pub sic: u8,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Antenna height above the ellipsoid, metres.
    pub height_m: f64,
    /// Optional name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
}

impl SensorInfo {
    /// The data source identifier.
    pub fn id(&self) -> DataSourceId {
        DataSourceId {
            sac: self.sac,
            sic: self.sic,
        }
    }

    /// The position.
    pub fn position(&self) -> Geodetic {
        Geodetic::from_degrees(self.lat_deg, self.lon_deg, self.height_m)
    }
}

/// Errors reading a sensor file.
#[derive(Debug, thiserror::Error)]
pub enum SensorsError {
    /// Unreadable.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// Not the expected JSON.
    #[error("{path}: {source}")]
    Parse {
        /// File.
        path: String,
        /// Cause (with line and column).
        #[source]
        source: serde_json::Error,
    },
    /// Values out of range or duplicated.
    #[error("{path}: sensor {index} ({sac}/{sic}): {reason}")]
    Invalid {
        /// File.
        path: String,
        /// Index in the list.
        index: usize,
        /// SAC.
        sac: u8,
        /// SIC.
        sic: u8,
        /// What is wrong.
        reason: &'static str,
    },
}

/// The sensor table.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sensors {
    by_id: BTreeMap<DataSourceId, SensorInfo>,
}

impl Sensors {
    /// A table of `list`.
    pub fn new(list: Vec<SensorInfo>) -> Self {
        Sensors {
            by_id: list.into_iter().map(|s| (s.id(), s)).collect(),
        }
    }

    /// Reads and checks a `sensors.json`.
    pub fn load(path: &Path) -> Result<Self, SensorsError> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SensorsError::Io {
            path: p.clone(),
            source,
        })?;
        let list: Vec<SensorInfo> =
            serde_json::from_str(&text).map_err(|source| SensorsError::Parse {
                path: p.clone(),
                source,
            })?;
        let mut seen = std::collections::BTreeSet::new();
        for (index, s) in list.iter().enumerate() {
            let invalid = |reason| SensorsError::Invalid {
                path: p.clone(),
                index,
                sac: s.sac,
                sic: s.sic,
                reason,
            };
            if !(s.lat_deg.is_finite() && s.lat_deg.abs() <= 90.0) {
                return Err(invalid("latitude outside ±90°"));
            }
            if !(s.lon_deg.is_finite() && s.lon_deg.abs() <= 180.0) {
                return Err(invalid("longitude outside ±180°"));
            }
            if !s.height_m.is_finite() || s.height_m.abs() > 10_000.0 {
                return Err(invalid("height not finite or beyond ±10 km"));
            }
            if !seen.insert(s.id()) {
                return Err(invalid("SAC/SIC listed twice"));
            }
        }
        Ok(Self::new(list))
    }

    /// Writes the table as JSON.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let list: Vec<&SensorInfo> = self.by_id.values().collect();
        std::fs::write(
            path,
            serde_json::to_string_pretty(&list).map_err(std::io::Error::other)? + "\n",
        )
    }

    /// The sensor with this SAC/SIC.
    pub fn get(&self, id: DataSourceId) -> Option<&SensorInfo> {
        self.by_id.get(&id)
    }

    /// Adds or replaces a sensor.
    pub fn insert(&mut self, s: SensorInfo) {
        self.by_id.insert(s.id(), s);
    }

    /// All sensors, by SAC/SIC.
    pub fn iter(&self) -> impl Iterator<Item = &SensorInfo> {
        self.by_id.values()
    }

    /// Number of sensors.
    pub fn len(&self) -> usize {
        self.by_id.len()
    }

    /// Whether the table is empty.
    pub fn is_empty(&self) -> bool {
        self.by_id.is_empty()
    }
}
