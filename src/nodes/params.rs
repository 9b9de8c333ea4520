//! Node parameters and ROS 2 command-line arguments.
//!
//! Parameters come from ROS 2 parameter files (`node_name: {ros__parameters: {...}}`, with
//! `/**` applying to every node and `/ns/name` to one node in a namespace), then from
//! `-p name:=value` overrides. ros2-client does not parse `--ros-args` or read
//! `ROS_DOMAIN_ID`, so this module does: `--ros-args -r __node:=N -r __ns:=/ns -r from:=to
//! -p k:=v --params-file F`, and `ROS_DOMAIN_ID` as the default domain.

use std::collections::BTreeMap;
use std::net::IpAddr;
use std::path::{Path, PathBuf};

use serde_yaml_ng::Value;

/// Errors in parameters or arguments.
#[derive(Debug, thiserror::Error)]
pub enum ParamError {
    /// Unreadable file.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// Not a parameter file.
    #[error("{path}: {reason}")]
    File {
        /// File.
        path: String,
        /// Why.
        reason: String,
    },
    /// A bad argument.
    #[error("argument '{arg}': {reason}")]
    Arg {
        /// The argument.
        arg: String,
        /// Why.
        reason: String,
    },
    /// A parameter of the wrong type or value.
    #[error("parameter {name}: {reason}")]
    Value {
        /// Name.
        name: String,
        /// Why.
        reason: String,
    },
}

/// A node's identity and parameters.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NodeArgs {
    /// Node name.
    pub name: String,
    /// Namespace ("/" by default).
    pub namespace: String,
    /// Topic remaps (from → to).
    pub remaps: BTreeMap<String, String>,
    /// Parameters.
    pub params: BTreeMap<String, Value>,
}

fn parse_scalar(v: &str) -> Value {
    serde_yaml_ng::from_str::<Value>(v).unwrap_or_else(|_| Value::String(v.to_string()))
}

impl NodeArgs {
    /// Defaults for a node named `name` in `/`.
    pub fn new(name: &str) -> Self {
        NodeArgs {
            name: name.to_string(),
            namespace: "/".to_string(),
            ..Default::default()
        }
    }

    /// Fully qualified node name.
    pub fn fqn(&self) -> String {
        if self.namespace == "/" {
            format!("/{}", self.name)
        } else {
            format!("{}/{}", self.namespace, self.name)
        }
    }

    /// Loads a ROS 2 parameter file; entries for this node (by name, `/ns/name`, or `/**`)
    /// are merged in (`/**` first, then the node's own).
    pub fn load_params_file(&mut self, path: &Path) -> Result<(), ParamError> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ParamError::Io {
            path: p.clone(),
            source,
        })?;
        let doc: Value = serde_yaml_ng::from_str(&text).map_err(|e| ParamError::File {
            path: p.clone(),
            reason: e.to_string(),
        })?;
        let Value::Mapping(top) = doc else {
            return Err(ParamError::File {
                path: p,
                reason: "expected a mapping of node names".into(),
            });
        };
        let mut matched = Vec::new();
        for (k, v) in &top {
            let Some(key) = k.as_str() else { continue };
            let rank = if key == "/**" {
                0
            } else if key == self.name
                || key == self.fqn()
                || key.trim_start_matches('/') == self.fqn().trim_start_matches('/')
            {
                1
            } else {
                continue;
            };
            let params = v.get("ros__parameters").ok_or_else(|| ParamError::File {
                path: p.clone(),
                reason: format!("'{key}' has no ros__parameters"),
            })?;
            let Value::Mapping(m) = params else {
                return Err(ParamError::File {
                    path: p.clone(),
                    reason: format!("'{key}.ros__parameters' is not a mapping"),
                });
            };
            matched.push((rank, m.clone()));
        }
        matched.sort_by_key(|(r, _)| *r);
        for (_, m) in matched {
            flatten("", &m, &mut self.params);
        }
        Ok(())
    }

    /// Parses ROS 2 arguments (after `--ros-args`): `-r`, `--remap`, `-p`, `--param`,
    /// `--params-file`. Unknown flags are an error.
    pub fn apply_ros_args(&mut self, args: &[String]) -> Result<(), ParamError> {
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let mut value = |flag: &str| {
                it.next().cloned().ok_or_else(|| ParamError::Arg {
                    arg: flag.to_string(),
                    reason: "missing value".into(),
                })
            };
            match a.as_str() {
                "--ros-args" | "--" => {}
                "-r" | "--remap" => {
                    let v = value(a)?;
                    let (from, to) = v.split_once(":=").ok_or_else(|| ParamError::Arg {
                        arg: v.clone(),
                        reason: "expected FROM:=TO".into(),
                    })?;
                    match from {
                        "__node" | "__name" => self.name = to.to_string(),
                        "__ns" => {
                            self.namespace = if to.is_empty() {
                                "/".into()
                            } else {
                                to.to_string()
                            }
                        }
                        _ => {
                            self.remaps.insert(from.to_string(), to.to_string());
                        }
                    }
                }
                "-p" | "--param" => {
                    let v = value(a)?;
                    let (k, val) = v.split_once(":=").ok_or_else(|| ParamError::Arg {
                        arg: v.clone(),
                        reason: "expected NAME:=VALUE".into(),
                    })?;
                    self.params.insert(k.to_string(), parse_scalar(val));
                }
                "--params-file" => {
                    let v = value(a)?;
                    self.load_params_file(Path::new(&v))?;
                }
                other => {
                    return Err(ParamError::Arg {
                        arg: other.to_string(),
                        reason: "unknown ROS argument".into(),
                    });
                }
            }
        }
        Ok(())
    }

    /// A string parameter.
    pub fn str(&self, name: &str) -> Option<String> {
        self.params.get(name).and_then(|v| match v {
            Value::String(s) => Some(s.clone()),
            Value::Number(n) => Some(n.to_string()),
            Value::Bool(b) => Some(b.to_string()),
            _ => None,
        })
    }

    /// A float parameter (integers accepted).
    pub fn f64(&self, name: &str) -> Result<Option<f64>, ParamError> {
        match self.params.get(name) {
            None => Ok(None),
            Some(Value::Number(n)) => n.as_f64().map(Some).ok_or_else(|| ParamError::Value {
                name: name.into(),
                reason: "not a number".into(),
            }),
            Some(Value::String(s)) => s.parse().map(Some).map_err(|_| ParamError::Value {
                name: name.into(),
                reason: format!("'{s}' is not a number"),
            }),
            Some(_) => Err(ParamError::Value {
                name: name.into(),
                reason: "not a number".into(),
            }),
        }
    }

    /// An unsigned integer parameter.
    pub fn u64(&self, name: &str) -> Result<Option<u64>, ParamError> {
        match self.params.get(name) {
            None => Ok(None),
            Some(Value::Number(n)) => n.as_u64().map(Some).ok_or_else(|| ParamError::Value {
                name: name.into(),
                reason: "not a non-negative integer".into(),
            }),
            Some(Value::String(s)) => s.parse().map(Some).map_err(|_| ParamError::Value {
                name: name.into(),
                reason: format!("'{s}' is not an integer"),
            }),
            Some(_) => Err(ParamError::Value {
                name: name.into(),
                reason: "not an integer".into(),
            }),
        }
    }

    /// A boolean parameter.
    pub fn bool(&self, name: &str) -> Result<Option<bool>, ParamError> {
        match self.params.get(name) {
            None => Ok(None),
            Some(Value::Bool(b)) => Ok(Some(*b)),
            Some(Value::String(s)) if s == "true" || s == "false" => Ok(Some(s == "true")),
            Some(_) => Err(ParamError::Value {
                name: name.into(),
                reason: "not true/false".into(),
            }),
        }
    }

    /// A list of strings (a YAML list, or one comma-separated string).
    pub fn list(&self, name: &str) -> Result<Option<Vec<String>>, ParamError> {
        match self.params.get(name) {
            None => Ok(None),
            Some(Value::Sequence(v)) => v
                .iter()
                .map(|x| match x {
                    Value::String(s) => Ok(s.clone()),
                    Value::Number(n) => Ok(n.to_string()),
                    _ => Err(ParamError::Value {
                        name: name.into(),
                        reason: "list of strings expected".into(),
                    }),
                })
                .collect::<Result<Vec<_>, _>>()
                .map(Some),
            Some(Value::String(s)) => Ok(Some(
                s.split(',')
                    .map(|x| x.trim().to_string())
                    .filter(|x| !x.is_empty())
                    .collect(),
            )),
            Some(_) => Err(ParamError::Value {
                name: name.into(),
                reason: "list expected".into(),
            }),
        }
    }

    /// A path parameter.
    pub fn path(&self, name: &str) -> Option<PathBuf> {
        self.str(name).map(PathBuf::from)
    }

    /// The DDS settings: `domain_id` (else `ROS_DOMAIN_ID`, else 0) and `interfaces`
    /// (addresses or interface names; loopback if absent).
    pub fn dds(&self) -> Result<super::bus::DdsSettings, ParamError> {
        let domain = match self.u64("domain_id")? {
            Some(d) => d,
            None => std::env::var("ROS_DOMAIN_ID")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(0),
        };
        if domain > 232 {
            return Err(ParamError::Value {
                name: "domain_id".into(),
                reason: "ROS 2 domains are 0-232".into(),
            });
        }
        let mut interfaces = Vec::new();
        for i in self.list("interfaces")?.unwrap_or_default() {
            let ip: IpAddr = match i.parse() {
                Ok(ip) => ip,
                Err(_) => IpAddr::V4(crate::source::interface_ipv4(&i).map_err(|reason| {
                    ParamError::Value {
                        name: "interfaces".into(),
                        reason,
                    }
                })?),
            };
            interfaces.push(ip);
        }
        if interfaces.is_empty() {
            interfaces.push(IpAddr::from([127, 0, 0, 1]));
        }
        Ok(super::bus::DdsSettings {
            domain_id: domain as u16,
            interfaces,
        })
    }
}

fn flatten(prefix: &str, m: &serde_yaml_ng::Mapping, out: &mut BTreeMap<String, Value>) {
    for (k, v) in m {
        let Some(k) = k.as_str() else { continue };
        let key = if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Mapping(inner) => flatten(&key, inner, out),
            other => {
                out.insert(key, other.clone());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ros_args_and_files() {
        let dir = std::env::temp_dir().join(format!("survfuse-params-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("p.yaml");
        std::fs::write(&f, "/**:\n  ros__parameters:\n    date: \"2026-03-02\"\n    rate: 1.0\nmy_ingest:\n  ros__parameters:\n    rate: 2.5\n    nested:\n      a: 3\nother:\n  ros__parameters:\n    rate: 9.0\n").unwrap();
        let mut a = NodeArgs::new("asterix_ingest");
        let args: Vec<String> = [
            "--ros-args",
            "-r",
            "__node:=my_ingest",
            "-r",
            "__ns:=/fusion",
            "--params-file",
            f.to_str().unwrap(),
            "-p",
            "input:=x.ast",
            "-r",
            "/a:=/b",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        a.apply_ros_args(&args).unwrap();
        assert_eq!(a.fqn(), "/fusion/my_ingest");
        assert_eq!(a.f64("rate").unwrap(), Some(2.5));
        assert_eq!(a.str("date").as_deref(), Some("2026-03-02"));
        assert_eq!(a.u64("nested.a").unwrap(), Some(3));
        assert_eq!(a.str("input").as_deref(), Some("x.ast"));
        assert_eq!(a.remaps.get("/a").map(String::as_str), Some("/b"));
        assert!(a.apply_ros_args(&["--bogus".to_string()]).is_err());
        std::fs::write(&f, "just text").unwrap();
        assert!(NodeArgs::new("x").load_params_file(&f).is_err());
        let dds = NodeArgs::new("x").dds().unwrap();
        assert_eq!(dds.interfaces, vec![IpAddr::from([127, 0, 0, 1])]);
    }
}
