//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// `../shared` beside the checkout, if present (it is in CI). Tests that need it print why
/// they skip and return.
pub fn shared_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared");
    if dir.is_dir() {
        Some(dir)
    } else {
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
