#!/usr/bin/env bash
# Builds the CroatiaControl `asterix` CLI (an independent ASTERIX decoder, GPL; used only as
# a test peer, never linked) from the asterix_decoder source distribution into DIR:
#   DIR/asterix       the CLI
#   DIR/config/asterix.ini   its category definitions list (pass with -d)
# Needs the package registry the first time (pip download), g++ and the expat headers
# (installed with apt-get when missing and running as root). Does nothing when DIR already
# holds this version.
set -euo pipefail
dir="${1:?usage: build-asterix-cli.sh DIR}"
version=0.7.11
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
marker="$dir/.survfuse-version"
if [ -x "$dir/asterix" ] && [ "$(cat "$marker" 2>/dev/null)" = "$version" ]; then
    echo "asterix CLI $version: up to date in $dir"
    exit 0
fi
if [ ! -f /usr/include/expat.h ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        apt-get update -qq && apt-get install -y -qq libexpat1-dev >/dev/null
    else
        echo "build-asterix-cli.sh: needs the expat headers (apt-get install libexpat1-dev)" >&2
        exit 1
    fi
fi
echo "asterix CLI $version: building in $dir"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 -m pip download -q --disable-pip-version-check --no-binary :all: --no-deps \
    "asterix_decoder==$version" -d "$work"
tar -xzf "$work/asterix_decoder-$version.tar.gz" -C "$work"
src="$work/asterix_decoder-$version/src"
g++ -O2 -w -DLINUX -I"$src/asterix" -I"$src/engine" -I"$src/main" \
    "$src/main/asterix.cpp" "$src"/engine/*.cxx "$src"/asterix/*.cpp "$src"/asterix/*.cxx \
    -x c "$src/asterix/asterixhdlcparsing.c" -x none -lexpat -o "$dir/asterix"
rm -rf "$dir/config"
cp -r "$work/asterix_decoder-$version/asterix/config" "$dir/config"
(cd "$dir/config" && { echo asterix_bds.xml; ls ./*.xml | sed 's|^\./||' | grep -v '^asterix_bds.xml$'; } > asterix.ini)

echo "$version" > "$marker"
