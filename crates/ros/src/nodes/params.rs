//! Node parameters and ROS 2 command-line arguments.
//!
//! Parameters come from ROS 2 parameter files (`node_name: {ros__parameters: {...}}`, with
//! `/**` applying to every node and `/ns/name` to one node in a namespace), then from
//! `-p name:=value` overrides. ros2-client does not parse `--ros-args` or read
//! `ROS_DOMAIN_ID`, so this module does: `--ros-args -r __node:=N -r __ns:=/ns -r from:=to
//! -p k:=v --params-file F`, and `ROS_DOMAIN_ID` as the default domain.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A parameter's value, as a parameter file or `-p NAME:=VALUE` gives it (YAML).
pub use serde_yaml_ng::Value;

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
        self.number(name, serde_yaml_ng::Number::as_f64, "a number", "a number")
    }

    /// An unsigned integer parameter.
    pub fn u64(&self, name: &str) -> Result<Option<u64>, ParamError> {
        self.number(
            name,
            serde_yaml_ng::Number::as_u64,
            "a non-negative integer",
            "an integer",
        )
    }

    /// A number parameter, from a YAML number (`of_number`, refused as not `number_kind`) or
    /// a string (parsed, refused as not `kind`).
    fn number<T: std::str::FromStr>(
        &self,
        name: &str,
        of_number: fn(&serde_yaml_ng::Number) -> Option<T>,
        number_kind: &str,
        kind: &str,
    ) -> Result<Option<T>, ParamError> {
        let bad = |reason: String| ParamError::Value {
            name: name.into(),
            reason,
        };
        match self.params.get(name) {
            None => Ok(None),
            Some(Value::Number(n)) => of_number(n)
                .map(Some)
                .ok_or_else(|| bad(format!("not {number_kind}"))),
            Some(Value::String(s)) => s
                .parse()
                .map(Some)
                .map_err(|_| bad(format!("'{s}' is not {kind}"))),
            Some(_) => Err(bad(format!("not {kind}"))),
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
}

/// A parameter type: how a YAML value becomes one (checked), and how its default is shown.
pub trait ParamValue: Sized {
    /// A short description of the accepted values, for `--help`.
    const KIND: &'static str;
    /// Converts a value; the error says what was wrong (the caller names the parameter).
    fn from_value(v: &Value) -> Result<Self, String>;
    /// The value as shown in `--help`.
    fn show(&self) -> String;
}

fn number(v: &Value) -> Result<f64, String> {
    match v {
        Value::Number(n) => n.as_f64().ok_or_else(|| format!("{n} is not a number")),
        Value::String(s) => s
            .trim()
            .parse()
            .map_err(|_| format!("'{s}' is not a number")),
        other => Err(format!("{} is not a number", show_value(other))),
    }
}

fn show_value(v: &Value) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| format!("{v:?}"))
}

impl ParamValue for f64 {
    const KIND: &'static str = "number";
    fn from_value(v: &Value) -> Result<Self, String> {
        let x = number(v)?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(format!("{x} is not finite"))
        }
    }
    fn show(&self) -> String {
        format!("{self}")
    }
}

macro_rules! int_param {
    ($t:ty, $kind:literal) => {
        impl ParamValue for $t {
            const KIND: &'static str = $kind;
            fn from_value(v: &Value) -> Result<Self, String> {
                let text = match v {
                    Value::Number(n) => n.to_string(),
                    Value::String(s) => s.trim().to_string(),
                    other => return Err(format!("{} is not an integer", show_value(other))),
                };
                text.parse::<$t>().map_err(|_| {
                    format!("{text} is not an integer in {}..={}", <$t>::MIN, <$t>::MAX)
                })
            }
            fn show(&self) -> String {
                self.to_string()
            }
        }
    };
}
int_param!(u8, "integer 0-255");
int_param!(u16, "integer 0-65535");
int_param!(u32, "integer");
int_param!(u64, "integer");
int_param!(usize, "integer");

impl ParamValue for survfuse_asterix::source::Framing {
    const KIND: &'static str = "auto, raw, pcap, final, gps or oradis";
    fn from_value(v: &Value) -> Result<Self, String> {
        match v {
            Value::String(s) => s.parse(),
            other => Err(format!("{} is not a framing", show_value(other))),
        }
    }
    fn show(&self) -> String {
        self.name().to_string()
    }
}

impl ParamValue for survfuse_core::estimate::bias::Combine {
    const KIND: &'static str = "information, thesis or joint";
    fn from_value(v: &Value) -> Result<Self, String> {
        match v {
            Value::String(s) => s.parse(),
            other => Err(format!("{} is not a method", show_value(other))),
        }
    }
    fn show(&self) -> String {
        self.name().to_string()
    }
}

impl ParamValue for bool {
    const KIND: &'static str = "true/false";
    fn from_value(v: &Value) -> Result<Self, String> {
        match v {
            Value::Bool(b) => Ok(*b),
            Value::String(s) if s == "true" || s == "false" => Ok(s == "true"),
            other => Err(format!("{} is not true or false", show_value(other))),
        }
    }
    fn show(&self) -> String {
        self.to_string()
    }
}

impl ParamValue for String {
    const KIND: &'static str = "text";
    fn from_value(v: &Value) -> Result<Self, String> {
        match v {
            Value::String(s) => Ok(s.clone()),
            Value::Number(n) => Ok(n.to_string()),
            Value::Bool(b) => Ok(b.to_string()),
            other => Err(format!("{} is not text", show_value(other))),
        }
    }
    fn show(&self) -> String {
        format!("\"{self}\"")
    }
}

impl ParamValue for PathBuf {
    const KIND: &'static str = "path";
    fn from_value(v: &Value) -> Result<Self, String> {
        let s = String::from_value(v)?;
        if s.is_empty() {
            return Err("an empty path".into());
        }
        Ok(PathBuf::from(s))
    }
    fn show(&self) -> String {
        self.display().to_string()
    }
}

impl<T: ParamValue> ParamValue for Option<T> {
    const KIND: &'static str = T::KIND;
    fn from_value(v: &Value) -> Result<Self, String> {
        match v {
            // null or an empty string: unset (a launch argument left empty)
            Value::Null => Ok(None),
            Value::String(s) if s.is_empty() => Ok(None),
            other => T::from_value(other).map(Some),
        }
    }
    fn show(&self) -> String {
        match self {
            Some(v) => v.show(),
            None => "(none)".into(),
        }
    }
}

impl ParamValue for Vec<String> {
    const KIND: &'static str = "list of text";
    fn from_value(v: &Value) -> Result<Self, String> {
        match v {
            Value::Sequence(items) => items.iter().map(String::from_value).collect(),
            // one comma-separated string, as ROS 2 command lines often give lists
            Value::String(s) => Ok(s
                .split(',')
                .map(|x| x.trim().to_string())
                .filter(|x| !x.is_empty())
                .collect()),
            Value::Null => Ok(Vec::new()),
            other => Err(format!("{} is not a list", show_value(other))),
        }
    }
    fn show(&self) -> String {
        format!("[{}]", self.join(", "))
    }
}

/// A duration in seconds: finite and not negative.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Seconds(pub f64);

impl Seconds {
    /// As a `Duration`, capped at a year; zero for a value that is not a non-negative number
    /// (parsing refuses those, but the field is public).
    pub fn duration(&self) -> std::time::Duration {
        std::time::Duration::try_from_secs_f64(self.0.min(365.0 * 86_400.0)).unwrap_or_default()
    }
}

impl ParamValue for Seconds {
    const KIND: &'static str = "seconds ≥ 0";
    fn from_value(v: &Value) -> Result<Self, String> {
        let x = number(v)?;
        if (0.0..=365.0 * 86_400.0).contains(&x) {
            Ok(Seconds(x))
        } else {
            Err(format!("{x} is not a duration (0 to a year, in seconds)"))
        }
    }
    fn show(&self) -> String {
        format!("{}", self.0)
    }
}

/// A positive, finite factor.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Positive(pub f64);

impl ParamValue for Positive {
    const KIND: &'static str = "number > 0";
    fn from_value(v: &Value) -> Result<Self, String> {
        let x = number(v)?;
        if x.is_finite() && x > 0.0 && x < 1e12 {
            Ok(Positive(x))
        } else {
            Err(format!("{x} is not a positive finite number"))
        }
    }
    fn show(&self) -> String {
        format!("{}", self.0)
    }
}

/// A calendar date, `YYYY-MM-DD` (years 1900-2199), as Unix days.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Date(pub i64);

impl ParamValue for Date {
    const KIND: &'static str = "YYYY-MM-DD";
    fn from_value(v: &Value) -> Result<Self, String> {
        let s = String::from_value(v)?;
        let days = survfuse_core::time::parse_date(&s)?;
        // 1900-01-01 .. 2199-12-31
        if !(-25_567..=84_005).contains(&days) {
            return Err(format!("'{s}' is outside the years 1900-2199"));
        }
        Ok(Date(days))
    }
    fn show(&self) -> String {
        let (y, m, d) = survfuse_core::time::civil_from_days(self.0);
        format!("{y:04}-{m:02}-{d:02}")
    }
}

/// One parameter as `--help` lists it.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamDoc {
    /// Name.
    pub name: &'static str,
    /// Accepted values.
    pub kind: &'static str,
    /// The default.
    pub default: String,
    /// What it does.
    pub doc: String,
}

/// A node's typed parameters: defaults in one place, every value checked.
pub trait Params: Default + Sized {
    /// The parameters with their defaults and docs.
    fn docs() -> Vec<ParamDoc>;
    /// Sets `name` from `v`; `Ok(false)` if it is not one of these parameters.
    fn set(&mut self, name: &str, v: &Value) -> Result<bool, ParamError>;
    /// Checks the parameters together (after every value is set).
    fn validate(&self) -> Result<(), ParamError> {
        Ok(())
    }
}

/// A field's parameter name (a raw identifier such as `r#loop` is the parameter `loop`).
pub fn field_name(s: &'static str) -> &'static str {
    s.strip_prefix("r#").unwrap_or(s)
}

/// Declares a parameter struct: each field with its type, default and doc comment.
#[macro_export]
macro_rules! node_params {
    ($(#[$m:meta])* $vis:vis struct $name:ident {
        $( $(#[doc = $doc:literal])+ $field:ident : $ty:ty = $default:expr ),* $(,)?
    }) => {
        $(#[$m])*
        #[derive(Debug, Clone, PartialEq)]
        $vis struct $name {
            $( $(#[doc = $doc])+ pub $field: $ty, )*
        }
        impl Default for $name {
            fn default() -> Self {
                $name { $( $field: $default, )* }
            }
        }
        impl $crate::nodes::params::Params for $name {
            fn docs() -> Vec<$crate::nodes::params::ParamDoc> {
                vec![$($crate::nodes::params::ParamDoc {
                    name: $crate::nodes::params::field_name(stringify!($field)),
                    kind: <$ty as $crate::nodes::params::ParamValue>::KIND,
                    default: $crate::nodes::params::ParamValue::show(&{ let d: $ty = $default; d }),
                    doc: [$($doc),+].iter().map(|l| l.trim()).collect::<Vec<_>>().join(" "),
                }),*]
            }
            fn set(
                &mut self,
                name: &str,
                v: &$crate::nodes::params::Value,
            ) -> Result<bool, $crate::nodes::params::ParamError> {
                $(if name == $crate::nodes::params::field_name(stringify!($field)) {
                    self.$field = <$ty as $crate::nodes::params::ParamValue>::from_value(v)
                        .map_err(|reason| $crate::nodes::params::ParamError::Value {
                            name: name.to_string(),
                            reason,
                        })?;
                    return Ok(true);
                })*
                Ok(false)
            }
        }
    };
}

impl NodeArgs {
    /// Fills `P` from the parameters: each value checked, an error naming the first bad
    /// one. Returns the parameters and whether each name was taken (`taken[name]`), so
    /// that names nobody takes can be reported.
    pub fn typed<P: Params>(&self, taken: &mut BTreeMap<String, bool>) -> Result<P, ParamError> {
        let mut p = P::default();
        for (name, v) in &self.params {
            let used = p.set(name, v)?;
            let e = taken.entry(name.clone()).or_insert(false);
            *e |= used;
        }
        p.validate()?;
        Ok(p)
    }
}

/// Lists parameters for `--help`.
pub fn help_table(title: &str, docs: &[ParamDoc]) -> String {
    use std::fmt::Write as _;
    let mut t = format!("{title}\n");
    for d in docs {
        let _ = writeln!(t, "  {:<28} {} (default {})", d.name, d.kind, d.default);
        if !d.doc.is_empty() {
            let _ = writeln!(t, "      {}", d.doc);
        }
    }
    t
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
    use std::net::IpAddr;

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
