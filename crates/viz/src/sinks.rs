//! Where the recording goes: .rrd files and running viewers, and the recording stream
//! that writes to them.

use std::path::PathBuf;

use re_sdk::RecordingStream;

use crate::error::{VizError, rr};

/// The application id of survfuse recordings.
pub const APP_ID: &str = "survfuse";

/// Where the recording goes.
#[derive(Debug, Clone, PartialEq)]
pub enum Sink {
    /// An .rrd file.
    Rrd(PathBuf),
    /// A running viewer (`rerun+http://127.0.0.1:9876/proxy` by default).
    Connect(String),
}

/// The default viewer address (a `rerun` viewer started on this machine).
pub const DEFAULT_VIEWER: &str = "rerun+http://127.0.0.1:9876/proxy";

/// How long [`Logger::finish`](crate::Logger::finish) waits for a viewer to take what was logged.
pub const DELIVERY_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(30);

/// Fails early, with a clear message, when nothing listens at a viewer address.
pub fn probe_viewer(url: &str) -> Result<(), VizError> {
    use std::net::ToSocketAddrs;
    let Some(rest) = url.split("://").nth(1) else {
        return Ok(());
    };
    let hostport = rest.split('/').next().unwrap_or(rest);
    let Ok(mut addrs) = hostport.to_socket_addrs() else {
        return Ok(());
    };
    let Some(addr) = addrs.next() else {
        return Ok(());
    };
    std::net::TcpStream::connect_timeout(&addr, std::time::Duration::from_secs(2))
        .map(|_| ())
        .map_err(|e| VizError::Url {
            url: url.to_string(),
            reason: format!("no viewer listens at {addr} ({e}); start one with `rerun`"),
        })
}

/// The recording stream writing to `sinks` (at least one), and the viewer address among
/// them if any.
pub(crate) fn open(sinks: &[Sink]) -> Result<(RecordingStream, Option<String>), VizError> {
    let mut boxed: Vec<Box<dyn re_sdk::sink::LogSink>> = Vec::new();
    for s in sinks {
        match s {
            Sink::Rrd(p) => boxed.push(Box::new(re_sdk::sink::FileSink::new(p).map_err(rr)?)),
            Sink::Connect(url) => {
                let uri = url.parse().map_err(|e| VizError::Url {
                    url: url.clone(),
                    reason: format!("{e}"),
                })?;
                probe_viewer(url)?;
                boxed.push(Box::new(re_sdk::sink::GrpcSink::new(uri)));
            }
        }
    }
    if boxed.is_empty() {
        return Err(VizError::Rerun(
            "no sink: give an .rrd path or a viewer to connect to".into(),
        ));
    }
    let rec = re_sdk::RecordingStreamBuilder::new(APP_ID)
        .set_sinks(boxed)
        .map_err(rr)?;
    let viewer = sinks.iter().find_map(|s| match s {
        Sink::Connect(u) => Some(u.clone()),
        Sink::Rrd(_) => None,
    });
    Ok((rec, viewer))
}
