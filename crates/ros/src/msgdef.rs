//! ROS 2 `.msg` definitions: a parser (enough of the syntax for our messages and their
//! standard dependencies) and the `ros2msg` schema text rosbag2 writes into MCAP files (the
//! message's text, then each dependency after a line of 80 `=` and `MSG: pkg/msg/Type`... as
//! rosbag2 does, `MSG: pkg/Type`).

use super::msg::{HEADER_DEFINITION, MESSAGES, RosMessage as _, TIME_DEFINITION};

/// A field's base type.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Base {
    /// A primitive: `bool`, `uint8`, …, `float64`, `string`.
    Primitive(String),
    /// A message type, fully qualified `pkg/Type`.
    Message(String),
}

/// Array-ness of a field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Array {
    /// A single value.
    None,
    /// `T[N]`.
    Fixed(usize),
    /// `T[]` or `T[<=N]`.
    Dynamic,
}

/// One field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Field {
    /// Name.
    pub name: String,
    /// Base type.
    pub base: Base,
    /// Array-ness.
    pub array: Array,
}

const PRIMITIVES: &[&str] = &[
    "bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
    "uint64", "float32", "float64", "string", "wstring",
];

/// Errors in a definition.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{package}/{name}: line {line}: {reason}")]
pub struct MsgError {
    /// Package of the message.
    pub package: String,
    /// Message name.
    pub name: String,
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub reason: String,
}

/// Parses a `.msg` text of `package` (so that unqualified types resolve to it; `Header`
/// resolves to `std_msgs/Header` as in ROS 2).
pub fn parse(package: &str, name: &str, text: &str) -> Result<Vec<Field>, MsgError> {
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let err = |reason: &str| MsgError {
            package: package.into(),
            name: name.into(),
            line: i + 1,
            reason: reason.into(),
        };
        let mut parts = line.split_whitespace();
        let (Some(ty), Some(fname)) = (parts.next(), parts.next()) else {
            return Err(err("expected 'TYPE NAME'"));
        };
        if fname.contains('=') || parts.next().is_some_and(|p| p.starts_with('=')) {
            continue; // a constant
        }
        let (base_s, array) = match ty.find('[') {
            Some(k) => {
                let inner = ty[k + 1..]
                    .strip_suffix(']')
                    .ok_or_else(|| err("unterminated array"))?;
                let array = if inner.is_empty() || inner.starts_with("<=") {
                    Array::Dynamic
                } else {
                    Array::Fixed(inner.parse().map_err(|_| err("bad array size"))?)
                };
                (&ty[..k], array)
            }
            None => (ty, Array::None),
        };
        let base_s = base_s.split("<=").next().unwrap_or(base_s);
        let base = if PRIMITIVES.contains(&base_s) {
            Base::Primitive(base_s.to_string())
        } else if base_s == "Header" {
            Base::Message("std_msgs/Header".into())
        } else if base_s.contains('/') {
            Base::Message(base_s.to_string())
        } else {
            Base::Message(format!("{package}/{base_s}"))
        };
        out.push(Field {
            name: fname.to_string(),
            base,
            array,
        });
    }
    Ok(out)
}

/// The definition text of a known message `pkg/Type`.
pub fn definition(full: &str) -> Option<&'static str> {
    match full {
        "std_msgs/Header" => Some(HEADER_DEFINITION),
        "builtin_interfaces/Time" => Some(TIME_DEFINITION),
        "mavros_msgs/ADSBVehicle" => Some(super::msg::AdsbVehicle::DEFINITION),
        _ => match full.strip_prefix("survfuse_msgs/") {
            Some(name) => MESSAGES.iter().find(|(n, _)| *n == name).map(|(_, d)| *d),
            None => super::stdmsg::DEFINITIONS
                .iter()
                .find(|(n, _)| *n == full)
                .map(|(_, d)| *d),
        },
    }
}

/// The package, name and definition text of a known message `pkg/Type`.
fn known(full: &str) -> Result<(&str, &str, &'static str), MsgError> {
    let (pkg, name) = full.split_once('/').unwrap_or(("", full));
    let text = definition(full).ok_or_else(|| MsgError {
        package: pkg.into(),
        name: name.into(),
        line: 0,
        reason: "unknown message".into(),
    })?;
    Ok((pkg, name, text))
}

/// Whether the message `full` begins with a `std_msgs/Header` (whose stamp and frame the
/// recorder reads from the serialized bytes).
pub fn starts_with_header(full: &str) -> bool {
    known(full)
        .ok()
        .and_then(|(pkg, name, text)| parse(pkg, name, text).ok())
        .and_then(|f| f.into_iter().next())
        .is_some_and(|f| {
            f.base == Base::Message("std_msgs/Header".into()) && f.array == Array::None
        })
}

/// Every message `full` depends on, depth first, each once (not including itself).
pub fn dependencies(full: &str) -> Result<Vec<String>, MsgError> {
    fn walk(full: &str, seen: &mut Vec<String>) -> Result<(), MsgError> {
        let (pkg, name, text) = known(full)?;
        for f in parse(pkg, name, text)? {
            if let Base::Message(m) = f.base
                && !seen.contains(&m)
            {
                seen.push(m.clone());
                walk(&m, seen)?;
            }
        }
        Ok(())
    }
    let mut seen = Vec::new();
    walk(full, &mut seen)?;
    Ok(seen)
}

/// The `ros2msg` schema text of `full` as rosbag2 writes it: its definition, then for each
/// dependency a line of 80 `=`, `MSG: pkg/Type` and the dependency's definition.
pub fn schema_text(full: &str) -> Result<String, MsgError> {
    let (_, _, text) = known(full)?;
    let mut out = text.trim_end().to_string();
    out.push('\n');
    for dep in dependencies(full)? {
        out.push_str(&"=".repeat(80));
        out.push('\n');
        out.push_str(&format!("MSG: {dep}\n"));
        out.push_str(definition(&dep).unwrap_or("").trim_end());
        out.push('\n');
    }
    Ok(out)
}

/// `pkg/Type` → `pkg/msg/Type`, the form of type names in bags and type hashes.
pub fn ros2_type_name(full: &str) -> String {
    match full.split_once('/') {
        Some((pkg, name)) if !name.contains('/') => format!("{pkg}/msg/{name}"),
        _ => full.to_string(),
    }
}

fn field_type_id(base: &Base) -> u8 {
    match base {
        Base::Message(_) => 1,
        Base::Primitive(p) => match p.as_str() {
            "int8" => 2,
            "uint8" => 3,
            "int16" => 4,
            "uint16" => 5,
            "int32" => 6,
            "uint32" => 7,
            "int64" => 8,
            "uint64" => 9,
            "float32" => 10,
            "float64" => 11,
            "char" => 13,
            "bool" => 15,
            "byte" => 16,
            "string" => 17,
            "wstring" => 18,
            _ => 0,
        },
    }
}

/// The ROS 2 type description hash (REP 2011, `RIHS01_` + SHA-256 of the type description
/// JSON: the type's fields with type ids, capacities and nested type names, and every
/// referenced type sorted by name; no comments, no default values), as rosbag2 writes into
/// `metadata.yaml`. The JSON is laid out as Python's `json.dumps` does (`", "`, `": "`).
pub fn type_hash(full: &str) -> Result<String, MsgError> {
    use sha2::{Digest, Sha256};
    use std::fmt::Write as _;
    fn describe(full: &str) -> Result<String, MsgError> {
        let (pkg, name, text) = known(full)?;
        let fields = parse(pkg, name, text)?;
        let mut out = String::new();
        let _ = write!(
            out,
            "{{\"type_name\": {}, \"fields\": [",
            serde_json::Value::from(ros2_type_name(full))
        );
        for (i, f) in fields.iter().enumerate() {
            let (inc, capacity) = match f.array {
                Array::None => (0, 0),
                Array::Fixed(n) => (48, n),
                Array::Dynamic => (144, 0),
            };
            let nested = match &f.base {
                Base::Message(m) => ros2_type_name(m),
                Base::Primitive(_) => String::new(),
            };
            if i > 0 {
                out.push_str(", ");
            }
            let _ = write!(
                out,
                "{{\"name\": {}, \"type\": {{\"type_id\": {}, \"capacity\": {capacity}, \"string_capacity\": 0, \"nested_type_name\": {}}}}}",
                serde_json::Value::from(f.name.clone()),
                inc + field_type_id(&f.base),
                serde_json::Value::from(nested)
            );
        }
        out.push_str("]}");
        Ok(out)
    }
    let mut refs: Vec<String> = dependencies(full)?;
    refs.sort_by_key(|d| ros2_type_name(d));
    let mut json = format!(
        "{{\"type_description\": {}, \"referenced_type_descriptions\": [",
        describe(full)?
    );
    for (i, r) in refs.iter().enumerate() {
        if i > 0 {
            json.push_str(", ");
        }
        json.push_str(&describe(r)?);
    }
    json.push_str("]}");
    let digest = Sha256::digest(json.as_bytes());
    let mut hex = String::with_capacity(64);
    for b in digest {
        let _ = write!(hex, "{b:02x}");
    }
    Ok(format!("RIHS01_{hex}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_hashes_match_ros_2() {
        // the hashes ROS 2 Jazzy publishes for these standard types
        assert_eq!(
            type_hash("std_msgs/Header").unwrap(),
            "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01"
        );
        assert_eq!(
            type_hash("builtin_interfaces/Time").unwrap(),
            "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197"
        );
        assert_eq!(ros2_type_name("std_msgs/Header"), "std_msgs/msg/Header");
    }

    #[test]
    fn parses_our_messages() {
        for (name, text) in MESSAGES {
            let f = parse("survfuse_msgs", name, text).unwrap();
            assert!(!f.is_empty(), "{name}");
        }
        let f = parse(
            "survfuse_msgs",
            "Segment",
            definition("survfuse_msgs/Segment").unwrap(),
        )
        .unwrap();
        assert_eq!(
            f[0],
            Field {
                name: "header".into(),
                base: Base::Message("std_msgs/Header".into()),
                array: Array::None
            }
        );
        assert!(f.iter().any(|x| x.name == "plots"
            && x.array == Array::Dynamic
            && x.base == Base::Message("survfuse_msgs/RadarPlot".into())));
        let r = parse(
            "p",
            "X",
            "float64[2] d\nint32 A=3\nstring<=5 s\nuint8[<=4] b # c\n",
        )
        .unwrap();
        assert_eq!(r.len(), 3);
        assert_eq!(r[0].array, Array::Fixed(2));
        assert_eq!(r[2].array, Array::Dynamic);
    }

    #[test]
    fn schema_text_lists_dependencies_once() {
        let s = schema_text("survfuse_msgs/Segment").unwrap();
        assert_eq!(s.matches("MSG: std_msgs/Header").count(), 1);
        assert_eq!(s.matches("MSG: builtin_interfaces/Time").count(), 1);
        assert!(
            s.contains("MSG: survfuse_msgs/RadarPlot")
                && s.contains("MSG: survfuse_msgs/AdsbReport")
        );
        assert!(s.contains(&format!("{}\nMSG: ", "=".repeat(80))));
    }
}
