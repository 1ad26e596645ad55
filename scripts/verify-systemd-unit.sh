#!/usr/bin/env bash
# Checks systemd/uprightd.service with `systemd-analyze verify`, failing on ANY diagnostic
# (verify exits 0 on unknown keys and unparsable values; it only prints them).
#
#   scripts/verify-systemd-unit.sh [BINARY]
#
# The unit's ExecStart binary, /usr/local/bin/uprightd, does not exist on a build machine, and
# verify rejects a unit whose command is missing. So a copy of the unit is verified with only
# the ExecStart binary replaced: by BINARY if given, else by target/release/uprightd if it was
# built, else by a placeholder executable in a temp dir (said so). Every other line is verified
# as shipped. A second run on a deliberately broken copy proves verify still reports problems.
set -euo pipefail
cd "$(dirname "$0")/.."

unit=systemd/uprightd.service
shipped_bin=/usr/local/bin/uprightd

command -v systemd-analyze >/dev/null || {
    echo "systemd-analyze is required (Debian: apt-get install systemd)"
    exit 1
}
grep -q "^ExecStart=$shipped_bin " "$unit" || {
    echo "$unit: ExecStart does not start $shipped_bin any more; update $0"
    exit 1
}

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

bin="${1:-}"
if [ -z "$bin" ] && [ -x target/release/uprightd ]; then
    bin="$PWD/target/release/uprightd"
fi
if [ -z "$bin" ]; then
    bin="$tmp/uprightd"
    printf '#!/bin/sh\nexit 0\n' >"$bin"
    chmod 0755 "$bin"
    echo "note: no uprightd binary built; ExecStart is checked against a placeholder executable"
fi
case "$bin" in /*) ;; *) bin="$PWD/$bin" ;; esac
[ -x "$bin" ] || { echo "$bin: not an executable"; exit 1; }

verify() { # unit file → prints diagnostics, returns verify's status
    systemd-analyze verify "$1" 2>&1
}

sed "s|^ExecStart=$shipped_bin |ExecStart=$bin |" "$unit" >"$tmp/uprightd.service"
status=0
out="$(verify "$tmp/uprightd.service")" || status=$?
if [ "$status" -ne 0 ] || [ -n "$out" ]; then
    echo "$unit: systemd-analyze verify failed (exit $status):"
    printf '%s\n' "${out//$tmp\/uprightd.service/$unit}"
    exit 1
fi

# Self-test: the same check must catch an unknown key.
mkdir "$tmp/broken"
sed 's/^\[Service\]$/[Service]\nUprightVerifySelfTest=1/' "$tmp/uprightd.service" >"$tmp/broken/uprightd.service"
broken="$(verify "$tmp/broken/uprightd.service" || true)"
if ! grep -q UprightVerifySelfTest <<<"$broken"; then
    echo "self-test: systemd-analyze verify did not report an unknown key; this check proves nothing"
    exit 1
fi

echo "$unit: systemd-analyze verify clean ($(systemd-analyze --version | head -n 1), ExecStart=$bin)"
