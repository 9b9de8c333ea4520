//! ROS 2 `.msg` definitions: a parser (enough of the syntax for our messages and their
//! standard dependencies) and the `ros2msg` schema text rosbag2 writes into MCAP files (the
//! message's text, then each dependency after a line of 80 `=` and `MSG: pkg/msg/Type`... as
//! rosbag2 does, `MSG: pkg/Type`).

use super::msg::{HEADER_DEFINITION, MESSAGES, TIME_DEFINITION};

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
        _ => {
            let name = full.strip_prefix("survfuse_msgs/")?;
            MESSAGES.iter().find(|(n, _)| *n == name).map(|(_, d)| *d)
        }
    }
}

/// Every message `full` depends on, depth first, each once (not including itself).
pub fn dependencies(full: &str) -> Result<Vec<String>, MsgError> {
    fn walk(full: &str, seen: &mut Vec<String>) -> Result<(), MsgError> {
        let (pkg, name) = full.split_once('/').unwrap_or(("", full));
        let text = definition(full).ok_or_else(|| MsgError {
            package: pkg.into(),
            name: name.into(),
            line: 0,
            reason: "unknown message".into(),
        })?;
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
    let (pkg, name) = full.split_once('/').unwrap_or(("", full));
    let text = definition(full).ok_or_else(|| MsgError {
        package: pkg.into(),
        name: name.into(),
        line: 0,
        reason: "unknown message".into(),
    })?;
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

#[cfg(test)]
mod tests {
    use super::*;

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
