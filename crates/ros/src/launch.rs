//! Launch files: a subset of the ROS 2 YAML launch format.
//!
//! ```yaml
//! launch:
//!   - arg: {name: input, default: out/smoke/asterix.ast}
//!   - node:
//!       pkg: survfuse
//!       exec: asterix_ingest
//!       name: asterix_ingest          # optional, default the exec
//!       namespace: /                  # optional
//!       param:
//!         - {name: input, value: "$(var input)"}
//!         - {from: "$(dirname)/params/smoke.yaml"}   # a ROS 2 parameter file
//!       remap:
//!         - {from: /surveillance/radar/plots, to: /plots}
//! ```
//!
//! Substitutions: `$(var NAME)` (an `arg`, overridable as `NAME:=VALUE` on the command line),
//! `$(env NAME)` and `$(env NAME DEFAULT)`, `$(dirname)` (the launch file's folder).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_yaml_ng::Value;

use crate::nodes::params::NodeArgs;

/// One node to start.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeSpec {
    /// Package (must be `survfuse`).
    pub pkg: String,
    /// Executable: the node kind.
    pub exec: String,
    /// Parameter files, in order.
    pub param_files: Vec<PathBuf>,
    /// Inline parameters (applied after the files), as YAML values.
    pub params: Vec<(String, Value)>,
    /// Name, namespace, remaps (parameters not loaded yet).
    pub args: NodeArgs,
}

impl NodeSpec {
    /// A survfuse node `exec`, named after its kind, with parameter files and inline
    /// parameters (what a launch file's `node` entry says, built in code).
    pub fn new(exec: &str, param_files: &[PathBuf], params: Vec<(&str, Value)>) -> Self {
        NodeSpec {
            pkg: "survfuse".into(),
            exec: exec.into(),
            param_files: param_files.to_vec(),
            params: params
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
            args: NodeArgs::new(exec),
        }
    }

    /// The node's arguments with its parameter files and inline parameters applied.
    pub fn node_args(&self) -> Result<NodeArgs, crate::nodes::params::ParamError> {
        let mut a = self.args.clone();
        for f in &self.param_files {
            a.load_params_file(f)?;
        }
        for (k, v) in &self.params {
            a.params.insert(k.clone(), v.clone());
        }
        Ok(a)
    }

    /// The command-line arguments a node process needs: `--ros-args -r __node:=… -r __ns:=…
    /// --params-file … -p k:=v -r from:=to`.
    pub fn ros_args(&self) -> Vec<String> {
        let mut v = vec![
            "--ros-args".to_string(),
            "-r".into(),
            format!("__node:={}", self.args.name),
            "-r".into(),
            format!("__ns:={}", self.args.namespace),
        ];
        for f in &self.param_files {
            v.push("--params-file".into());
            v.push(f.display().to_string());
        }
        for (k, val) in &self.params {
            let text = match val {
                Value::String(s) => s.clone(),
                // flow style (JSON is YAML): block style does not survive one line
                Value::Sequence(_) | Value::Mapping(_) => serde_json::to_string(val)
                    .unwrap_or_else(|_| serde_yaml_ng::to_string(val).unwrap_or_default()),
                other => serde_yaml_ng::to_string(other)
                    .unwrap_or_default()
                    .trim()
                    .replace('\n', " "),
            };
            v.push("-p".into());
            v.push(format!("{k}:={text}"));
        }
        for (from, to) in &self.args.remaps {
            v.push("-r".into());
            v.push(format!("{from}:={to}"));
        }
        v
    }
}

/// Errors in a launch file.
#[derive(Debug, thiserror::Error)]
pub enum LaunchError {
    /// Unreadable.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// Bad content; `at` names the entry.
    #[error("{path}: {at}: {reason}")]
    Bad {
        /// File.
        path: String,
        /// Where (e.g. `launch[2].node.param[0]`).
        at: String,
        /// Why.
        reason: String,
    },
}

/// What `$(…)` substitutions read: the launch arguments so far, the file's directory, and
/// the file's name for errors.
struct Substitutions {
    vars: BTreeMap<String, String>,
    dir: PathBuf,
    path: String,
}

impl Substitutions {
    /// `text` with its substitutions made; `at` says where it stands, for errors.
    fn text(&self, text: &str, at: &str) -> Result<String, LaunchError> {
        let bad = |reason: String| LaunchError::Bad {
            path: self.path.clone(),
            at: at.into(),
            reason,
        };
        let mut out = String::new();
        let mut rest = text;
        while let Some(i) = rest.find("$(") {
            out.push_str(&rest[..i]);
            let after = &rest[i + 2..];
            let j = after
                .find(')')
                .ok_or_else(|| bad(format!("unterminated substitution in '{text}'")))?;
            let inner = after[..j].trim();
            let mut parts = inner.split_whitespace();
            match (parts.next(), parts.next(), parts.next()) {
                (Some("var"), Some(name), None) => out.push_str(
                    self.vars
                        .get(name)
                        .ok_or_else(|| bad(format!("undefined launch argument '{name}'")))?,
                ),
                (Some("env"), Some(name), default) => {
                    match std::env::var(name) {
                        Ok(v) => out.push_str(&v),
                        Err(_) => out.push_str(default.ok_or_else(|| {
                            bad(format!("environment variable {name} is not set"))
                        })?),
                    }
                }
                (Some("dirname"), None, None) => out.push_str(&self.dir.display().to_string()),
                _ => return Err(bad(format!("unsupported substitution '$({inner})'"))),
            }
            rest = &after[j + 1..];
        }
        out.push_str(rest);
        Ok(out)
    }

    /// A parameter value with the substitutions made in its strings, each substituted
    /// scalar read back as the type it reads as.
    fn value(&self, v: &Value, at: &str) -> Result<Value, LaunchError> {
        Ok(match v {
            Value::String(s) => {
                let t = self.text(s, at)?;
                // a substituted scalar takes the type it reads as ("1.5" → number), as ROS 2 does
                if t != *s {
                    serde_yaml_ng::from_str::<Value>(&t)
                        .ok()
                        .filter(|v| !matches!(v, Value::Mapping(_)))
                        .unwrap_or(Value::String(t))
                } else {
                    Value::String(t)
                }
            }
            Value::Sequence(items) => Value::Sequence(
                items
                    .iter()
                    .map(|x| self.value(x, at))
                    .collect::<Result<_, _>>()?,
            ),
            other => other.clone(),
        })
    }
}

/// The items of the list `key` of the launch entry `node` (none without one), each with
/// where it stands (`{at}.{key}[j]`); `path` is the file, for errors.
fn list_items<'v>(
    node: &'v Value,
    key: &str,
    at: &str,
    path: &str,
) -> Result<Vec<(String, &'v Value)>, LaunchError> {
    let Some(list) = node.get(key) else {
        return Ok(Vec::new());
    };
    let list = list.as_sequence().ok_or_else(|| LaunchError::Bad {
        path: path.into(),
        at: format!("{at}.{key}"),
        reason: "expected a list".into(),
    })?;
    Ok(list
        .iter()
        .enumerate()
        .map(|(j, item)| (format!("{at}.{key}[{j}]"), item))
        .collect())
}

/// Parses a launch file; `overrides` are `NAME:=VALUE` arguments from the command line, and
/// every node's `exec` must be one of `nodes`.
pub fn parse(
    path: &Path,
    overrides: &[(String, String)],
    nodes: &crate::nodes::Registry,
) -> Result<Vec<NodeSpec>, LaunchError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| LaunchError::Io {
        path: p.clone(),
        source,
    })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let dir = if dir.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        dir
    };
    let mut subst = Substitutions {
        vars: BTreeMap::new(),
        dir,
        path: p.clone(),
    };
    let bad = |at: String, reason: String| LaunchError::Bad {
        path: p.clone(),
        at,
        reason,
    };
    let doc: Value =
        serde_yaml_ng::from_str(&text).map_err(|e| bad("file".into(), e.to_string()))?;
    let list = doc
        .get("launch")
        .and_then(Value::as_sequence)
        .ok_or_else(|| bad("file".into(), "expected a top-level 'launch:' list".into()))?;
    let given: BTreeMap<&str, &str> = overrides
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    let mut out = Vec::new();
    for (i, entry) in list.iter().enumerate() {
        let at = format!("launch[{i}]");
        if let Some(arg) = entry.get("arg") {
            let name = arg
                .get("name")
                .and_then(Value::as_str)
                .ok_or_else(|| bad(format!("{at}.arg"), "needs a name".into()))?;
            let value = match given.get(name) {
                Some(v) => v.to_string(),
                None => match arg.get("default") {
                    Some(Value::String(s)) => subst.text(s, &at)?,
                    Some(v) => serde_yaml_ng::to_string(v)
                        .unwrap_or_default()
                        .trim()
                        .to_string(),
                    None => {
                        return Err(bad(
                            format!("{at}.arg"),
                            format!(
                                "argument '{name}' has no default and was not given (pass {name}:=VALUE)"
                            ),
                        ));
                    }
                },
            };
            subst.vars.insert(name.to_string(), value);
        } else if let Some(node) = entry.get("node") {
            let at = format!("{at}.node");
            let get = |k: &str| -> Result<Option<String>, LaunchError> {
                match node.get(k) {
                    None => Ok(None),
                    Some(Value::String(s)) => subst.text(s, &at).map(Some),
                    Some(_) => Err(bad(format!("{at}.{k}"), "expected a string".into())),
                }
            };
            let pkg = get("pkg")?.ok_or_else(|| bad(at.clone(), "needs pkg".into()))?;
            if pkg != "survfuse" {
                return Err(bad(
                    format!("{at}.pkg"),
                    format!("'{pkg}': only survfuse nodes can be launched"),
                ));
            }
            let exec = get("exec")?.ok_or_else(|| bad(at.clone(), "needs exec".into()))?;
            if let Err(e) = nodes.get(&exec) {
                return Err(bad(format!("{at}.exec"), e.to_string()));
            }
            let mut args = NodeArgs::new(&get("name")?.unwrap_or_else(|| exec.clone()));
            if let Some(ns) = get("namespace")? {
                args.namespace = if ns.is_empty() { "/".into() } else { ns };
            }
            let mut param_files = Vec::new();
            let mut params = Vec::new();
            for (pat, item) in list_items(node, "param", &at, &p)? {
                if let Some(from) = item.get("from").and_then(Value::as_str) {
                    param_files.push(PathBuf::from(subst.text(from, &pat)?));
                } else {
                    let name = item
                        .get("name")
                        .and_then(Value::as_str)
                        .ok_or_else(|| bad(pat.clone(), "needs name and value, or from".into()))?;
                    let value = item.get("value").ok_or_else(|| {
                        bad(pat.clone(), format!("parameter '{name}' has no value"))
                    })?;
                    params.push((name.to_string(), subst.value(value, &pat)?));
                }
            }
            for (rat, item) in list_items(node, "remap", &at, &p)? {
                let (Some(from), Some(to)) = (
                    item.get("from").and_then(Value::as_str),
                    item.get("to").and_then(Value::as_str),
                ) else {
                    return Err(bad(rat, "needs from and to".into()));
                };
                args.remaps
                    .insert(subst.text(from, &rat)?, subst.text(to, &rat)?);
            }
            out.push(NodeSpec {
                pkg,
                exec,
                param_files,
                params,
                args,
            });
        } else {
            return Err(bad(at, "expected 'arg' or 'node'".into()));
        }
    }
    let mut names = std::collections::BTreeSet::new();
    for n in &out {
        if !names.insert(n.args.fqn()) {
            return Err(bad(
                "launch".into(),
                format!("two nodes named {}", n.args.fqn()),
            ));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Writes `yaml` as `l.yaml` into a fresh directory named after `tag`; returns the
    /// directory and the file.
    fn launch_file(tag: &str, yaml: &str) -> (PathBuf, PathBuf) {
        let dir = std::env::temp_dir().join(format!("survfuse-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("l.yaml");
        std::fs::write(&f, yaml).unwrap();
        (dir, f)
    }

    /// Parses `f` with `overrides` and the built-in nodes.
    fn parse_builtin(
        f: &Path,
        overrides: &[(String, String)],
    ) -> Result<Vec<NodeSpec>, LaunchError> {
        parse(f, overrides, &crate::nodes::Registry::builtin())
    }

    /// The message of the error parsing `yaml`, written over `f`, gives.
    fn error_of(f: &Path, yaml: &str) -> String {
        std::fs::write(f, yaml).unwrap();
        parse_builtin(f, &[]).unwrap_err().to_string()
    }

    #[test]
    fn parses_args_substitutions_and_errors() {
        let (dir, f) = launch_file(
            "launch",
            "launch:\n  - arg: {name: input, default: a.ast}\n  - arg: {name: rate, default: 2.5}\n  - node:\n      pkg: survfuse\n      exec: asterix_ingest\n      param:\n        - {name: input, value: \"$(var input)\"}\n        - {name: rate, value: \"$(var rate)\"}\n        - {from: \"$(dirname)/p.yaml\"}\n      remap:\n        - {from: /a, to: /b}\n  - node: {pkg: survfuse, exec: track_association, name: assoc, namespace: /x}\n",
        );
        let nodes = parse_builtin(&f, &[("input".into(), "b.ast".into())]).unwrap();
        assert_eq!(nodes.len(), 2);
        assert_eq!(
            nodes[0].params[0],
            ("input".into(), Value::String("b.ast".into()))
        );
        assert_eq!(nodes[0].params[1].1.as_f64(), Some(2.5));
        assert_eq!(nodes[0].param_files[0], dir.join("p.yaml"));
        assert_eq!(nodes[1].args.fqn(), "/x/assoc");
        let ra = nodes[0].ros_args();
        assert!(ra.contains(&"input:=b.ast".to_string()) && ra.contains(&"/a:=/b".to_string()));
        assert!(
            error_of(&f, "launch:\n  - node: {pkg: other, exec: x}\n")
                .contains("launch[0].node.pkg")
        );
        assert!(
            error_of(&f, "launch:\n  - node: {pkg: survfuse, exec: asterix_ingest, param: [{name: x, value: \"$(var nope)\"}]}\n")
                .contains("nope")
        );
        std::fs::write(&f, "nonsense: 1\n").unwrap();
        assert!(parse_builtin(&f, &[]).is_err());
    }

    #[test]
    fn list_parameters_survive_the_command_line() {
        let (_, f) = launch_file(
            "launch-l",
            "launch:\n  - node:\n      pkg: survfuse\n      exec: recorder\n      param:\n        - {name: end_after, value: [asterix_ingest, track_association]}\n        - {name: qos, value: {depth: 3}}\n",
        );
        let nodes = parse_builtin(&f, &[]).unwrap();
        let mut a = crate::nodes::params::NodeArgs::new("recorder");
        a.apply_ros_args(&nodes[0].ros_args()).unwrap();
        assert_eq!(
            a.list("end_after").unwrap().unwrap(),
            vec![
                "asterix_ingest".to_string(),
                "track_association".to_string()
            ]
        );
        assert_eq!(a.params["qos"]["depth"].as_u64(), Some(3));
    }
}
