#!/usr/bin/env bash
# scripts/can-tests.sh [TEST-FILTER...]: the CAN bus tests (tests/can_bus.rs) on a real vcan0.
#
# Builds the test binary and the binaries it starts (uprightd, uprightctl, upright) on the host,
# then runs it inside a QEMU guest with SocketCAN and vcan0 (scripts/vcan-vm.sh) with
# UPRIGHT_REQUIRE_VCAN=1, so that a missing bus is a failure rather than a skip. Needs root
# (see vcan-vm.sh); extra arguments go to the test binary (e.g. a test name filter).
set -euo pipefail
cd "$(dirname "$0")/.."

start=$(date +%s)
build_log=$(mktemp)
trap 'rm -f "$build_log"' EXIT
if ! cargo test --no-run --test can_bus 2>"$build_log"; then
  cat "$build_log" >&2
  exit 1
fi
bin=$(sed -n 's/^ *Executable tests\/can_bus.rs (\(.*\))$/\1/p' "$build_log" | tail -n 1)
[ -x "$bin" ] || { cat "$build_log" >&2; echo "can-tests: no test binary found" >&2; exit 1; }
built=$(date +%s)
echo "can-tests: built in $((built - start)) s; running $bin in the VM" >&2

# Every test in tests/can_bus.rs is #[ignore]d on the host (no bus): run them here with
# --ignored. The stand-up needs the simulator at real-time pace; a software-emulated guest
# simulates about 8x slower than real time, so without KVM the daemon and the virtual robot of
# that test run on a clock slowed 20x (UPRIGHT_CAN_SLOWDOWN, see tests/can_bus.rs).
slowdown=${UPRIGHT_CAN_SLOWDOWN:-}
if [ -z "$slowdown" ]; then
  slowdown=1
  if ! { [ -w /dev/kvm ] && grep -qwE 'vmx|svm' /proc/cpuinfo && [ ! -d /sys/module/kvm_pvm ] \
     && [ "${UPRIGHT_VM_ACCEL:-auto}" != tcg ]; }; then
    slowdown=20
    echo "can-tests: no KVM: the stand-up runs on a clock slowed ${slowdown}x" >&2
  fi
fi

set +e
scripts/vcan-vm.sh env UPRIGHT_REQUIRE_VCAN=1 UPRIGHT_CAN_SLOWDOWN="$slowdown" RUST_BACKTRACE=1 \
  "$bin" --test-threads=1 --nocapture --ignored "$@"
status=$?
set -e
echo "can-tests: VM run $(( $(date +%s) - built )) s, total $(( $(date +%s) - start )) s, status $status" >&2
exit "$status"
