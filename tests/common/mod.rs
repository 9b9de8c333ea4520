//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod domains;
#[allow(unused_imports)]
pub use domains::{Domain, domain};

use std::path::PathBuf;

/// `../shared` beside the checkout, if present (it is in CI). Tests that need it print why
/// they skip and return — unless `SURVFUSE_REQUIRE_SHARED=1` (which `.ci/run` sets): then a
/// missing `../shared` fails the test instead of letting it pass without having run.
pub fn shared_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared");
    if dir.is_dir() {
        Some(dir)
    } else {
        assert!(
            std::env::var_os("SURVFUSE_REQUIRE_SHARED").is_none_or(|v| v != "1"),
            "{} not found, and SURVFUSE_REQUIRE_SHARED=1 says the tests that need it must run",
            dir.display()
        );
        eprintln!(
            "SKIPPED: {} not found (the shared fixtures are present in CI)",
            dir.display()
        );
        None
    }
}

/// Path of the built `survfuse` binary.
pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_survfuse"))
}

/// A Python venv with the packages of `tests/interop/requirements/<name>.txt`, created on
/// first use (needs the package registry). `scripts/prepare-test-env.sh` creates the same
/// venvs ahead of time, which is what CI does before cutting the network off.
/// Location: `$SURVFUSE_VENVS/<name>`, by default `<target>/tmp/venvs/<name>`.
/// Returns the venv's `python`.
pub fn venv(name: &str) -> PathBuf {
    use std::process::Command;
    let req_path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/interop/requirements")
        .join(format!("{name}.txt"));
    let requirements = std::fs::read_to_string(&req_path)
        .unwrap_or_else(|e| panic!("{}: {e}", req_path.display()));
    let root = std::env::var_os("SURVFUSE_VENVS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("venvs"));
    let dir = root.join(name);
    let python = dir.join("bin/python");
    let marker = dir.join(".survfuse-requirements");
    if std::fs::read_to_string(&marker).ok().as_deref() == Some(requirements.as_str()) {
        return python;
    }
    std::fs::create_dir_all(&root).unwrap();
    // one creator at a time
    let lock = root.join(format!("{name}.lock"));
    let mut waited = 0;
    while std::fs::File::create_new(&lock).is_err() {
        std::thread::sleep(std::time::Duration::from_millis(200));
        waited += 1;
        if std::fs::read_to_string(&marker).ok().as_deref() == Some(requirements.as_str()) {
            return python;
        }
        assert!(waited < 3000, "timed out waiting for {}", lock.display());
    }
    let result = (|| {
        let _ = std::fs::remove_dir_all(&dir);
        let st = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&dir)
            .status()
            .map_err(|e| e.to_string())?;
        if !st.success() {
            return Err(format!("python3 -m venv {} failed", dir.display()));
        }
        let st = Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "-q",
                "--disable-pip-version-check",
                "-r",
            ])
            .arg(&req_path)
            .status()
            .map_err(|e| e.to_string())?;
        if !st.success() {
            return Err(format!(
                "pip install -r {} failed (no network? run scripts/prepare-test-env.sh first)",
                req_path.display()
            ));
        }
        std::fs::write(&marker, &requirements).map_err(|e| e.to_string())
    })();
    let _ = std::fs::remove_file(&lock);
    if let Err(e) = result {
        panic!("venv {name}: {e}");
    }
    python
}

/// A fresh scratch directory for one test.
pub fn scratch(test: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("scratch")
        .join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `cmd` to its end; its output, or a panic with its standard error when it failed.
pub fn run_ok(cmd: &mut std::process::Command) -> std::process::Output {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{:?}: {e}", cmd.get_program()));
    assert!(
        out.status.success(),
        "{:?} failed: {}",
        cmd.get_program(),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// `survfuse eval` on the simulated feed `sim/input` with the simulation's sensor table and
/// truth; the caller adds the rest.
pub fn eval_cmd(sim: &std::path::Path, input: &str) -> std::process::Command {
    let mut cmd = std::process::Command::new(bin());
    cmd.args(["eval", "--input"])
        .arg(sim.join(input))
        .arg("--truth")
        .arg(sim.join("truth.jsonl"))
        .arg("--sensors")
        .arg(sim.join("sensors.json"));
    cmd
}

/// Simulates the preset `scenario` into `dir/sim`; returns that folder.
pub fn simulate(dir: &std::path::Path, scenario: &str) -> PathBuf {
    let out = dir.join("sim");
    run_ok(
        std::process::Command::new(bin())
            .args(["simulate", "--scenario", scenario, "--out"])
            .arg(&out),
    );
    out
}

/// Compares JSON trees, numbers to a relative 1e-9.
pub fn same_json(
    path: &str,
    a: &serde_json::Value,
    b: &serde_json::Value,
    diffs: &mut Vec<String>,
) {
    match (a, b) {
        (serde_json::Value::Object(x), serde_json::Value::Object(y)) => {
            for k in x
                .keys()
                .chain(y.keys())
                .collect::<std::collections::BTreeSet<_>>()
            {
                match (x.get(k), y.get(k)) {
                    (Some(p), Some(q)) => same_json(&format!("{path}.{k}"), p, q, diffs),
                    _ => diffs.push(format!("{path}.{k}: present on one side only")),
                }
            }
        }
        (serde_json::Value::Array(x), serde_json::Value::Array(y)) => {
            if x.len() != y.len() {
                diffs.push(format!("{path}: {} vs {} elements", x.len(), y.len()));
                return;
            }
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                same_json(&format!("{path}[{i}]"), p, q, diffs);
            }
        }
        (serde_json::Value::Number(p), serde_json::Value::Number(q)) => {
            let (p, q) = (p.as_f64().unwrap(), q.as_f64().unwrap());
            if (p - q).abs() > 1e-9 * p.abs().max(q.abs()).max(1.0) {
                diffs.push(format!("{path}: {p} vs {q}"));
            }
        }
        (p, q) if p == q => {}
        (p, q) => diffs.push(format!("{path}: {p} vs {q}")),
    }
}

pub fn read_json(p: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(
        &std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())),
    )
    .unwrap()
}

/// The results a command or a node wrote ([`survfuse::results::Results`]).
pub fn read_results(p: &std::path::Path) -> survfuse::results::Results {
    serde_json::from_str(
        &std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())),
    )
    .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// [`assert_same`] of two results.
pub fn assert_same_results(a: &survfuse::results::Results, b: &survfuse::results::Results) {
    assert_same(
        &serde_json::to_value(a).unwrap(),
        &serde_json::to_value(b).unwrap(),
    );
}

pub fn assert_same(a: &serde_json::Value, b: &serde_json::Value) {
    let mut d = Vec::new();
    same_json("results", a, b, &mut d);
    assert!(
        d.is_empty(),
        "{} differences: {:#?}",
        d.len(),
        &d[..d.len().min(10)]
    );
}

/// The CroatiaControl `asterix` CLI and its definitions list (`-d`), built on first use by
/// `scripts/build-asterix-cli.sh` (needs the package registry; `scripts/prepare-test-env.sh`
/// builds it ahead of time, which is what CI does before cutting the network off), in
/// `$SURVFUSE_VENVS/asterix-cli`, by default `<target>/tmp/venvs/asterix-cli`.
pub fn asterix_cli() -> (PathBuf, PathBuf) {
    let root = std::env::var_os("SURVFUSE_VENVS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("venvs"));
    let dir = root.join("asterix-cli");
    let (cli, ini) = (dir.join("asterix"), dir.join("config/asterix.ini"));
    if cli.is_file() && ini.is_file() {
        return (cli, ini);
    }
    std::fs::create_dir_all(&root).unwrap();
    let lock = root.join("asterix-cli.lock");
    let mut waited = 0;
    while std::fs::File::create_new(&lock).is_err() {
        std::thread::sleep(std::time::Duration::from_millis(200));
        waited += 1;
        if cli.is_file() && ini.is_file() {
            return (cli, ini);
        }
        assert!(waited < 3000, "timed out waiting for {}", lock.display());
    }
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scripts/build-asterix-cli.sh");
    let st = std::process::Command::new(&script).arg(&dir).status();
    let _ = std::fs::remove_file(&lock);
    match st {
        Ok(s) if s.success() => (cli, ini),
        other => panic!(
            "{} {} failed ({other:?}; no network? run scripts/prepare-test-env.sh first)",
            script.display(),
            dir.display()
        ),
    }
}

/// A child process whose standard output and error are read by threads while it runs: a
/// child that writes more than a pipe holds (64 KiB) would otherwise block on the full pipe
/// until somebody reads it — after it exits, which it then never does.
pub struct Drained {
    child: std::process::Child,
    out: Option<Pumped>,
    err: Option<Pumped>,
}

/// A pipe read by a thread into a buffer that can be looked at while the child runs.
type Pumped = (
    std::thread::JoinHandle<()>,
    std::sync::Arc<std::sync::Mutex<Vec<u8>>>,
);

/// Starts `cmd` with its standard output and error piped and drained.
pub fn spawn_drained(cmd: &mut std::process::Command) -> Drained {
    use std::process::Stdio;
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    fn pump(r: Option<impl std::io::Read + Send + 'static>) -> Option<Pumped> {
        r.map(|mut r| {
            let buf = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
            let b = buf.clone();
            let h = std::thread::spawn(move || {
                let mut chunk = [0u8; 8192];
                while let Ok(n) = r.read(&mut chunk) {
                    if n == 0 {
                        break;
                    }
                    if let Ok(mut v) = b.lock() {
                        v.extend_from_slice(&chunk[..n]);
                    }
                }
            });
            (h, buf)
        })
    }
    let out = pump(child.stdout.take());
    let err = pump(child.stderr.take());
    Drained { child, out, err }
}

impl Drained {
    /// SIGKILL (the output so far is kept).
    pub fn kill(&mut self) {
        let _ = self.child.kill();
    }

    /// Waits until the child has written `needle` on its standard output (true), or has
    /// ended or `limit` has passed without it (false).
    pub fn wait_for_stdout(&mut self, needle: &str, limit: std::time::Duration) -> bool {
        let start = std::time::Instant::now();
        loop {
            let seen = self.out.as_ref().is_some_and(|(_, b)| {
                b.lock()
                    .is_ok_and(|v| String::from_utf8_lossy(&v).contains(needle))
            });
            if seen {
                return true;
            }
            if start.elapsed() > limit || self.child.try_wait().ok().flatten().is_some() {
                return false;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
    }

    /// Waits for the end: its status and everything it wrote.
    pub fn wait(mut self) -> std::process::Output {
        let status = self.child.wait().unwrap();
        let join = |p: Option<Pumped>| {
            p.map(|(h, b)| {
                let _ = h.join();
                b.lock().map(|v| v.clone()).unwrap_or_default()
            })
            .unwrap_or_default()
        };
        std::process::Output {
            status,
            stdout: join(self.out.take()),
            stderr: join(self.err.take()),
        }
    }

    /// Waits at most `limit`; then kills it, and `Err` has what it wrote.
    pub fn wait_for(
        mut self,
        limit: std::time::Duration,
    ) -> Result<std::process::Output, std::process::Output> {
        let start = std::time::Instant::now();
        while self.child.try_wait().unwrap().is_none() {
            if start.elapsed() > limit {
                self.kill();
                return Err(self.wait());
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        Ok(self.wait())
    }
}
