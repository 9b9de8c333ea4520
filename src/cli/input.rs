//! Reading an ASTERIX input for the offline commands: the datagrams, the system plane and
//! the sensor table, from the flags or from what the input and the truth file say.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use anyhow::Context;

use survfuse::asterix::{Decoder, Record};
use survfuse::geo::{Geodetic, SystemPlane};
use survfuse::sensors::Sensors;
use survfuse::sim::truth::Truth;
use survfuse::source::{self, SourceOptions, SourceStats};

/// Flags shared by the offline commands.
#[derive(Debug, Clone, clap::Args)]
pub struct InputArgs {
    /// ASTERIX input: raw file, pcap or pcapng.
    #[arg(long)]
    pub input: PathBuf,
    /// Sensor table (sensors.json); radars missing from it are learned from CAT034 I120.
    #[arg(long)]
    pub sensors: Option<PathBuf>,
    /// Truth file (truth.jsonl from `survfuse simulate`) to compare with.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// System reference point `LAT,LON` in degrees (default: the truth's, else the mean of
    /// the radar positions).
    #[arg(long, value_parser = parse_lat_lon)]
    pub reference: Option<(f64, f64)>,
    /// pcap: only UDP datagrams to this destination port.
    #[arg(long)]
    pub port: Option<u16>,
}

fn parse_lat_lon(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s.split_once(',').ok_or("expected LAT,LON")?;
    let (lat, lon): (f64, f64) = (
        a.trim().parse().map_err(|_| "bad latitude")?,
        b.trim().parse().map_err(|_| "bad longitude")?,
    );
    if lat.abs() > 89.0 || lon.abs() > 180.0 {
        return Err("latitude within ±89°, longitude within ±180°".into());
    }
    Ok((lat, lon))
}

/// A loaded input.
pub struct Input {
    /// The datagrams.
    pub datagrams: Vec<Vec<u8>>,
    /// Source counters.
    pub source: SourceStats,
    /// The system plane.
    pub plane: SystemPlane,
    /// Known sensors.
    pub sensors: Sensors,
    /// The truth, if given.
    pub truth: Option<Truth>,
}

/// Reads every datagram of `path`.
pub fn read_datagrams(
    path: &Path,
    port: Option<u16>,
) -> anyhow::Result<(Vec<Vec<u8>>, SourceStats)> {
    let mut src = source::open_file(
        path,
        &SourceOptions {
            port,
            idle_timeout_s: None,
        },
    )?;
    let mut out = Vec::new();
    let stats = src.run(&mut |d| {
        out.push(d.payload.to_vec());
        ControlFlow::Continue(())
    })?;
    Ok((out, stats))
}

impl InputArgs {
    /// Loads everything.
    pub fn load(&self) -> anyhow::Result<Input> {
        let (datagrams, source) = read_datagrams(&self.input, self.port)?;
        let truth = match &self.truth {
            Some(p) => Some(Truth::load(p)?),
            None => None,
        };
        let sensors = match &self.sensors {
            Some(p) => Sensors::load(p)?,
            None => Sensors::default(),
        };
        let reference = if let Some((lat, lon)) = self.reference {
            Geodetic::from_degrees(lat, lon, 0.0)
        } else if let Some(t) = &truth {
            t.reference
        } else {
            mean_radar_position(&sensors, &datagrams).with_context(|| {
                format!("{}: no --reference, no truth, and no radar position known (sensor file or CAT034 I120)", self.input.display())
            })?
        };
        Ok(Input {
            datagrams,
            source,
            plane: SystemPlane::new(reference),
            sensors,
            truth,
        })
    }
}

/// The mean position of the known radars: from the table, else from CAT034 I120.
fn mean_radar_position(sensors: &Sensors, datagrams: &[Vec<u8>]) -> Option<Geodetic> {
    let mut pts: Vec<Geodetic> = sensors.iter().map(|s| s.position()).collect();
    if pts.is_empty() {
        let mut seen = std::collections::BTreeMap::new();
        let mut d = Decoder::with_categories(vec![34]);
        for dg in datagrams {
            d.decode(
                dg,
                0,
                |r| {
                    if let Record::Cat034(c) = r.record
                        && let (Some(id), Some(p)) = (c.i010, c.i120)
                    {
                        seen.entry(id).or_insert(Geodetic::from_degrees(
                            p.latitude_deg,
                            p.longitude_deg,
                            0.0,
                        ));
                    }
                },
                |_| {},
            );
        }
        pts = seen.into_values().collect();
    }
    if pts.is_empty() {
        return None;
    }
    let n = pts.len() as f64;
    Some(Geodetic::from_degrees(
        pts.iter().map(|g| g.lat_deg()).sum::<f64>() / n,
        pts.iter().map(|g| g.lon_deg()).sum::<f64>() / n,
        0.0,
    ))
}
