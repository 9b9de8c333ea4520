#!/usr/bin/env bash
# One feature set for build and test: after `cargo build --release`, the README's test build
# (`cargo test --release --no-run`) must not compile again any crate the release build
# compiled — only the workspace's own targets and the dev-dependencies that only tests use.
# A dev-dependency that switches on a feature of a shared crate would rebuild that crate and
# everything above it; this fails, naming them, when that happens. Prints both build times.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"
mkdir -p "$target"
build_json="$target/check-one-build.build.json"
test_json="$target/check-one-build.test.json"
t0=$(date +%s)
cargo build --release --timings --message-format json > "$build_json"
t1=$(date +%s)
cargo test --release --no-run --message-format json > "$test_json"
t2=$(date +%s)
python3 - "$build_json" "$test_json" <<'PY'
import json, os, sys

def artifacts(path):
    out = []
    with open(path) as f:
        for line in f:
            try:
                m = json.loads(line)
            except ValueError:
                continue
            if m.get("reason") == "compiler-artifact":
                out.append(m)
    return out

# A crate is keyed by package and optimisation level: a build script's dependency (opt-level 0
# under the release profile's build-override) that a test also links for the target (opt-level
# 3) is two different builds by design; the same package at the same level built again means
# its features changed.
def key(m):
    return (m["package_id"], m.get("profile", {}).get("opt_level"))

# the workspace's own crates (the root package and crates/*): their test targets are new builds
root = os.path.realpath(".") + os.sep
def ours(m):
    return os.path.realpath(m.get("manifest_path", "")).startswith(root)
built = {key(m) for m in artifacts(sys.argv[1]) if not ours(m)}
again = sorted({"%s (opt-level %s)" % key(m) for m in artifacts(sys.argv[2])
                if not m.get("fresh", True) and key(m) in built})
if again:
    print("check-one-build: the test build compiled again %d crate(s) the release build had compiled:" % len(again))
    for p in again[:30]:
        print("  " + p)
    print("a dev-dependency switches on features the normal build lacks: add them to the normal dependencies (Cargo.toml)")
    sys.exit(1)
print("check-one-build: the test build compiled none of the release build's %d dependency crates again" % len(built))
PY
echo "check-one-build: cargo build --release $((t1 - t0)) s, then cargo test --release --no-run $((t2 - t1)) s (timings: $target/cargo-timings/)"
