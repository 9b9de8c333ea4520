//! What every node takes and knows: the parameters common to all ([`CommonParams`]), the
//! system plane, date and sensor table they fix ([`Common`]), and the DDS settings.

use std::collections::BTreeMap;
use std::net::IpAddr;
use std::path::PathBuf;

use super::bus::DdsSettings;
use super::params::{Date, NodeArgs, ParamError, Seconds};
use survfuse_core::geo::{Geodetic, SystemPlane};
use survfuse_core::sensors::Sensors;

crate::node_params! {
    /// Parameters every node takes.
    pub struct CommonParams {
        /// Latitude of the system reference point (the tangent point of the system plane),
        /// degrees. Without it: the centroid of the sensor table's positions, else what the
        /// data say (ingest decides and every message names its plane).
        reference_lat_deg: Option<f64> = None,
        /// Longitude of the system reference point, degrees.
        reference_lon_deg: Option<f64> = None,
        /// Recording date, YYYY-MM-DD: ASTERIX times are times of day. Default: a pcap's or
        /// bag's own time stamps, else 1970-01-01.
        date: Option<Date> = None,
        /// Sensor table (sensors.json: kind, SAC/SIC, position of each sensor).
        sensors: Option<PathBuf> = None,
        /// ROS domain id (default: ROS_DOMAIN_ID, else 0).
        domain_id: Option<u8> = None,
        /// Interfaces DDS may use, by address or name (default: loopback only).
        interfaces: Vec<String> = Vec::new(),
        /// The other nodes of the launch (the launcher sets it): a node sends nothing until
        /// each has announced itself and its writers have matched their readers.
        peers: Vec<String> = Vec::new(),
        /// Nodes whose end of stream ends this one (default: the node's upstream).
        end_after: Option<Vec<String>> = None,
        /// Once the upstream nodes have ended, give up on messages still missing when
        /// nothing has arrived for this long.
        eos_timeout_s: Seconds = Seconds(30.0),
        /// How long to wait for peers and readers at start-up.
        startup_timeout_s: Seconds = Seconds(30.0),
        /// Keep the final status and the writers alive this long after the end.
        linger_s: Seconds = Seconds(2.0),
        /// After the end, keep the writers alive until every node that subscribes to this
        /// one's topics has taken all of it (their statuses say); give up when they have
        /// taken nothing more for this long.
        deliver_timeout_s: Seconds = Seconds(10.0),
        /// Flow control: hold a publication while a node that subscribes to the topic has
        /// taken this many fewer of its messages than were published (from its statuses),
        /// so that no reader falls further behind than its history. 0: each topic's own
        /// (25 000 reports, 150 segments and at most 8 MiB of them; the topic table of the
        /// book's node-set page, `docs/src/nodes.md`).
        max_in_flight: u64 = 0,
        /// Without peers: readers of a source's first topic to wait for before it sends.
        wait_for_subscribers: usize = 1,
    }
}

/// What every node knows of the system: its plane (when configured), the recording date,
/// the sensor table.
#[derive(Debug, Clone)]
pub struct Common {
    /// The system plane, when the parameters or the sensor table fix it.
    pub plane: Option<SystemPlane>,
    /// Recording date, Unix days.
    pub date_days: i64,
    /// Whether the date was given.
    pub date_given: bool,
    /// Known sensors.
    pub sensors: Sensors,
}

impl Common {
    /// From the common parameters.
    pub fn from_params(c: &CommonParams) -> Result<Self, ParamError> {
        let sensors = match &c.sensors {
            Some(p) => Sensors::load(p).map_err(|e| ParamError::Value {
                name: "sensors".into(),
                reason: e.to_string(),
            })?,
            None => Sensors::default(),
        };
        let plane = match (c.reference_lat_deg, c.reference_lon_deg) {
            (Some(lat), Some(lon)) => {
                if lat.abs() > 89.0 {
                    return Err(ParamError::Value {
                        name: "reference_lat_deg".into(),
                        reason: format!("{lat} is not a latitude within ±89°"),
                    });
                }
                if lon.abs() > 180.0 {
                    return Err(ParamError::Value {
                        name: "reference_lon_deg".into(),
                        reason: format!("{lon} is not a longitude within ±180°"),
                    });
                }
                Some(SystemPlane::new(Geodetic::from_degrees(lat, lon, 0.0)))
            }
            (None, None) if !sensors.is_empty() => {
                let n = sensors.len() as f64;
                let p = Geodetic::from_degrees(
                    sensors.iter().map(|s| s.lat_deg).sum::<f64>() / n,
                    sensors.iter().map(|s| s.lon_deg).sum::<f64>() / n,
                    0.0,
                );
                Some(SystemPlane::new(p))
            }
            (None, None) => None,
            (Some(_), None) => {
                return Err(ParamError::Value {
                    name: "reference_lon_deg".into(),
                    reason: "needed with reference_lat_deg".into(),
                });
            }
            (None, Some(_)) => {
                return Err(ParamError::Value {
                    name: "reference_lat_deg".into(),
                    reason: "needed with reference_lon_deg".into(),
                });
            }
        };
        Ok(Common {
            plane,
            date_days: c.date.map_or(0, |d| d.0),
            date_given: c.date.is_some(),
            sensors,
        })
    }
}

impl NodeArgs {
    /// The DDS settings: `domain_id` (else `ROS_DOMAIN_ID`, else 0) and `interfaces`
    /// (addresses or interface names; loopback if absent).
    pub fn dds(&self) -> Result<DdsSettings, ParamError> {
        let c: CommonParams = self.typed(&mut BTreeMap::new())?;
        let domain = match c.domain_id {
            Some(d) => d,
            None => match std::env::var("ROS_DOMAIN_ID") {
                Ok(v) => v.trim().parse().map_err(|_| ParamError::Value {
                    name: "ROS_DOMAIN_ID".into(),
                    reason: format!("'{v}' is not a domain id"),
                })?,
                Err(_) => 0,
            },
        };
        if domain > 232 {
            return Err(ParamError::Value {
                name: "domain_id".into(),
                reason: format!("{domain}: ROS 2 domains are 0-232"),
            });
        }
        let mut interfaces = Vec::new();
        for i in &c.interfaces {
            let ip: IpAddr = match i.parse() {
                Ok(ip) => ip,
                Err(_) => IpAddr::V4(survfuse_asterix::source::interface_ipv4(i).map_err(
                    |reason| ParamError::Value {
                        name: "interfaces".into(),
                        reason,
                    },
                )?),
            };
            interfaces.push(ip);
        }
        if interfaces.is_empty() {
            interfaces.push(IpAddr::from([127, 0, 0, 1]));
        }
        Ok(DdsSettings {
            domain_id: u16::from(domain),
            interfaces,
        })
    }
}
