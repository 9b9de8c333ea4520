#!/usr/bin/env bash
# Creates the Python venvs the interoperability tests use (one per file in
# tests/interop/requirements/), where the tests look for them:
#   $SURVFUSE_VENVS/<name>, default <cargo target dir>/tmp/venvs/<name>,
# and builds the CroatiaControl asterix CLI (the real-recordings test's peer) beside them,
# in $SURVFUSE_VENVS/asterix-cli.
# The tests create a missing venv themselves; CI runs this first because its test step has
# no network.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-$PWD/target}"
root="${SURVFUSE_VENVS:-$target/tmp/venvs}"
mkdir -p "$root"
for req in tests/interop/requirements/*.txt; do
    name=$(basename "$req" .txt)
    dir="$root/$name"
    marker="$dir/.survfuse-requirements"
    if [ -f "$marker" ] && cmp -s "$marker" "$req"; then
        echo "venv $name: up to date"
        continue
    fi
    echo "venv $name: creating in $dir"
    rm -rf "$dir"
    python3 -m venv "$dir"
    "$dir/bin/python" -m pip install -q --disable-pip-version-check -r "$req"
    cp "$req" "$marker"
done
scripts/build-asterix-cli.sh "$root/asterix-cli"
