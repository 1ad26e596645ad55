#!/usr/bin/env bash
# scripts/vcan-vm.sh CMD [ARG...]: run CMD inside a throw-away QEMU guest that has SocketCAN.
#
# Why: CI hosts and containers often run kernels without CAN (socket(AF_CAN) fails with
# EAFNOSUPPORT) and cannot load modules. The guest boots Debian's stock kernel (which ships
# can, can_raw and vcan as modules), sees the host's filesystem read-only over virtio-9p (the
# working directory read-write, so build outputs and test files land on the host), gets fresh
# tmpfs mounts for /tmp, /run and /dev/shm (iceoryx2 keeps its state there), brings up vcan0 and
# vcan1, runs CMD in the same working directory with the same environment and powers off.
# CMD's stdout and stderr are streamed to ours; our exit status is CMD's.
#
# Needs root (apt-get, and QEMU reading the whole filesystem). Installs what is missing:
# qemu-system-x86, busybox-static, kmod, iproute2, can-utils (and xz-utils), and unpacks the
# current linux-image-amd64 kernel package into the cache (nothing is installed into /boot).
# The first run downloads and prepares the kernel (~30 s); later runs boot in a few seconds
# with KVM, 6–8 s with software emulation (TCG).
#
# Environment:
#   UPRIGHT_VM_CACHE    kernel + initramfs cache (default /var/cache/upright-vm)
#   UPRIGHT_VM_MEM      guest memory (default 2G)      UPRIGHT_VM_CPUS  vCPUs (default: host's)
#   UPRIGHT_VM_TIMEOUT  seconds before the guest is killed (default 1200; exit 124)
#   UPRIGHT_VM_ACCEL    kvm | tcg | auto (default auto: KVM when it can really be used)
#   UPRIGHT_VM_VERBOSE  1: kernel messages and boot timings on stderr
# Exit status: CMD's, 124 on timeout, 125 when the guest could not be set up.
set -euo pipefail

cache=${UPRIGHT_VM_CACHE:-/var/cache/upright-vm}
mem=${UPRIGHT_VM_MEM:-2G}
cpus=${UPRIGHT_VM_CPUS:-$(nproc)}
limit=${UPRIGHT_VM_TIMEOUT:-1200}
verbose=${UPRIGHT_VM_VERBOSE:-0}

say() { if [ "$verbose" = 1 ]; then echo "vcan-vm: $*" >&2; fi; }
fail() { echo "vcan-vm: $*" >&2; exit 125; }

[ $# -ge 1 ] || fail "usage: $0 CMD [ARG...]"
[ "$(id -u)" -eq 0 ] || fail "run as root (QEMU shares / with the guest; packages may be installed)"

# ---------------------------------------------------------------------------- host tools
missing=()
have() { command -v "$1" >/dev/null 2>&1; }
have qemu-system-x86_64 || missing+=(qemu-system-x86)
[ -x /bin/busybox ] || missing+=(busybox-static)
have modprobe || missing+=(kmod)
have ip || missing+=(iproute2)
have candump || missing+=(can-utils)
have xz || missing+=(xz-utils)
if [ ${#missing[@]} -gt 0 ]; then
  say "apt-get install ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >&2 || true
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2 || fail "cannot install ${missing[*]}"
fi

# ---------------------------------------------------------------------------- kernel
# linux-image-amd64 (the generic flavour: -cloud-amd64 has neither CAN nor 9p) points at the
# current versioned package; unpack it once per version.
mkdir -p "$cache"
pkg=$(cat "$cache/current" 2>/dev/null || true)
if [ -z "$pkg" ] || [ ! -e "$cache/$pkg/ready" ]; then
  apt-cache show linux-image-amd64 >/dev/null 2>&1 || apt-get update -qq >&2
  pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*\).*/\1/p' | head -n 1)
  [ -n "$pkg" ] || fail "linux-image-amd64 does not resolve to a kernel package"
  say "preparing $pkg"
  rm -rf "${cache:?}/$pkg"
  mkdir -p "$cache/$pkg/deb" && chmod 777 "$cache/$pkg/deb"  # apt-get download runs as _apt
  (cd "$cache/$pkg/deb" && apt-get download -qq "$pkg" >&2) || fail "apt-get download $pkg failed"
  dpkg-deb -x "$cache/$pkg"/deb/*.deb "$cache/$pkg/root"
  rm -rf "$cache/$pkg/deb"
  kver=$(ls "$cache/$pkg/root/lib/modules")
  depmod -b "$cache/$pkg/root" "$kver"
  # An uncompressed vmlinux boots through the PVH entry point, which saves the in-guest
  # decompression (seconds under TCG). Keep the bzImage when that is not possible.
  img=$cache/$pkg/root/boot/vmlinuz-$kver
  if grep -q '^CONFIG_PVH=y' "$cache/$pkg/root/boot/config-$kver"; then
    at=$(LC_ALL=C grep -obUaP '\xfd7zXZ\x00' "$img" | head -n 1 | cut -d: -f1 || true)
    if [ -n "$at" ] && tail -c +$((at + 1)) "$img" | xz -dc --single-stream > "$cache/$pkg/vmlinux" 2>/dev/null \
       && [ "$(head -c 4 "$cache/$pkg/vmlinux" | od -An -tx1 | tr -d ' ')" = 7f454c46 ]; then
      say "using the uncompressed kernel (PVH)"
    else
      rm -f "$cache/$pkg/vmlinux"
    fi
  fi
  touch "$cache/$pkg/ready"
  echo "$pkg" > "$cache/current"
fi
kroot=$cache/$pkg/root
kver=$(ls "$kroot/lib/modules")
kernel=$kroot/boot/vmlinuz-$kver
[ -s "$cache/$pkg/vmlinux" ] && kernel=$cache/$pkg/vmlinux

# The initramfs carries this script's guest init, so it is keyed by this script's hash: an
# edited script never boots a stale init.
initrd=$cache/$pkg/initrd-$(sha256sum "$0" | cut -c1-16).cpio
if [ ! -s "$initrd" ]; then
  kver=$(ls "$cache/$pkg/root/lib/modules")
  # initramfs: static busybox plus the modules for 9p over virtio-pci and for CAN.
  work=$(mktemp -d)
  mkdir -p "$work"/{bin,dev,proc,sys,host,ctl,mods}
  cp /bin/busybox "$work/bin/"
  : > "$work/mods/list"
  for m in virtio_pci 9pnet_virtio 9p overlay can can_raw vcan; do
    modprobe -d "$cache/$pkg/root" -S "$kver" --show-depends "$m" | awk '$1 == "insmod" { print $2 }' |
      while read -r f; do
        b=$(basename "$f")
        grep -qx "$b" "$work/mods/list" || { cp "$f" "$work/mods/"; echo "$b" >> "$work/mods/list"; }
      done
  done
  cat > "$work/init" <<'INIT'
#!/bin/busybox sh
# Guest PID 1, stage 1: mount the host's / and switch to it.
/bin/busybox --install -s /bin
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
for m in $(cat /mods/list); do insmod "/mods/$m" 2>/dev/null; done
die() { echo "vcan-vm guest: $*" > /dev/ttyS1; echo 125 > /ctl/status; poweroff -f; }
p9="trans=virtio,version=9p2000.L,msize=512000"
mount -t 9p -o "$p9" ctl /ctl || die "cannot mount the control share"
mount -t 9p -o "$p9,ro,cache=loose" host /host || die "cannot mount the host's /"
. /ctl/env                                    # KVER, CWD
for d in /tmp /run /var/tmp; do mount -t tmpfs -o mode=1777 tmpfs "/host$d" || die "tmpfs $d"; done
mount -t devtmpfs devtmpfs /host/dev
mkdir -p /host/dev/shm /host/dev/pts
mount -t tmpfs -o mode=1777 tmpfs /host/dev/shm
mount -t devpts -o ptmxmode=666 devpts /host/dev/pts
mount -t proc proc /host/proc
mount -t sysfs sysfs /host/sys
# The working directory may lie under one of the fresh tmpfs mounts (a clone in /tmp): make
# its mount point there first.
mkdir -p "/host$CWD" 2>/dev/null || true
mount -t 9p -o "$p9,cache=mmap" cwd "/host$CWD" || die "cannot mount $CWD read-write"
# The guest kernel's modules where modprobe looks (a tmpfs over the host's read-only ones).
lib=/host/lib; [ -L "$lib" ] && lib=/host/usr/lib
mount -t tmpfs tmpfs "$lib/modules" 2>/dev/null || {
  mkdir -p /ovl && mount -t tmpfs tmpfs /ovl && mkdir -p /ovl/up /ovl/work
  mount -t overlay -o "lowerdir=$lib,upperdir=/ovl/up,workdir=/ovl/work" overlay "$lib" || die "no place for modules"
  mkdir -p "$lib/modules"
}
mkdir -p "$lib/modules/$KVER" /host/run/vcan-vm
mount --bind "/host$MODDIR" "$lib/modules/$KVER"
mount --bind /ctl /host/run/vcan-vm
ip link set lo up
for n in 0 1; do ip link add dev vcan$n type vcan && ip link set vcan$n up; done
umount /proc /sys
exec switch_root /host /bin/bash /run/vcan-vm/stage2
INIT
  chmod +x "$work/init"
  (cd "$work" && find . | /bin/busybox cpio -o -H newc 2>/dev/null) > "$initrd.tmp" && mv "$initrd.tmp" "$initrd"
  rm -rf "$work"
fi

# ---------------------------------------------------------------------------- this run
ctl=$(mktemp -d /tmp/vcan-vm.XXXXXX)
qemu_pid='' out_pid='' err_pid=''
cleanup() {
  for p in $qemu_pid $out_pid $err_pid; do kill "$p" 2>/dev/null || true; done
  rm -rf "$ctl"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

cwd=$(pwd -P)
printf 'KVER=%q\nMODDIR=%q\nCWD=%q\n' "$kver" "$kroot/lib/modules/$kver" "$cwd" > "$ctl/env"

# Stage 2 runs as PID 1 in the host's root: the command with the host's environment, its
# stdout on ttyS0 and stderr on ttyS1 (through pipes, so it sees no terminal, as in CI).
{
  echo 'export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin'
  echo 'ln -sfn /proc/self/fd /dev/fd; ln -sf /proc/self/fd/0 /dev/stdin; ln -sf /proc/self/fd/1 /dev/stdout; ln -sf /proc/self/fd/2 /dev/stderr'
  echo 'stty -F /dev/ttyS0 raw -echo 2>/dev/null; stty -F /dev/ttyS1 raw -echo 2>/dev/null'
  echo 'exec </dev/null >/dev/ttyS0 2>/dev/ttyS1'
  echo 'cut -d" " -f1 /proc/uptime > /run/vcan-vm/booted_s'
  echo 'hostname vcan-vm'
  echo '[ -e /sys/class/net/vcan0 ] || { echo "vcan-vm: no vcan0 in the guest" >&2; echo 125 > /run/vcan-vm/status; /bin/busybox poweroff -f; }'
  export -p | grep -vE '^declare -x (PWD|OLDPWD|SHLVL|_|HOSTNAME|TMPDIR|TERM|DISPLAY|SSH_[A-Z_]*|XDG_[A-Z_]*)(=|$)' || true
  printf 'cd %q || { echo 125 > /run/vcan-vm/status; /bin/busybox poweroff -f; }\n' "$cwd"
  printf '( %s ) 2> >(cat >&2) | cat\n' "$(printf '%q ' "$@")"
  echo 'echo "${PIPESTATUS[0]}" > /run/vcan-vm/status'
  echo 'cut -d" " -f1 /proc/uptime > /run/vcan-vm/done_s'
  echo 'wait; sync; /bin/busybox poweroff -f'
} > "$ctl/stage2"

accel=${UPRIGHT_VM_ACCEL:-auto}
if [ "$accel" = auto ]; then
  # /dev/kvm is not enough: nested PVM hosts expose it but only run PVM-patched guests.
  if [ -w /dev/kvm ] && grep -qwE 'vmx|svm' /proc/cpuinfo && [ ! -d /sys/module/kvm_pvm ]; then
    accel=kvm
  else
    accel=tcg
  fi
fi
case $accel in
  kvm) accel_args=(-accel kvm -cpu host) ;;
  *) accel_args=(-accel tcg,thread=multi,tb-size=256 -cpu max) ;;
esac
if [ "$verbose" = 1 ]; then console="console=ttyS1 loglevel=6"; else console="console=ttyS2 loglevel=4"; fi
say "kernel $kver, $accel, $cpus vCPU, $mem"

mkfifo "$ctl/out" "$ctl/err"
cat "$ctl/out" & out_pid=$!
cat "$ctl/err" >&2 & err_pid=$!
t0=$(date +%s.%N)
set +e
timeout --foreground -k 5 "$limit" qemu-system-x86_64 -nodefaults -no-user-config -M q35 \
  "${accel_args[@]}" -smp "$cpus" -m "$mem" -display none -vga none -nic none -no-reboot \
  -chardev "file,id=out,path=$ctl/out" -serial chardev:out \
  -chardev "file,id=err,path=$ctl/err" -serial chardev:err \
  -chardev "file,id=con,path=$ctl/console.log" -serial chardev:con \
  -kernel "$kernel" -initrd "$initrd" \
  -append "$console panic=-1 8250.nr_uarts=3 rootfstype=ramfs" \
  -fsdev "local,id=host,path=/,security_model=none,readonly=on,multidevs=remap" \
  -device virtio-9p-pci,fsdev=host,mount_tag=host \
  -fsdev "local,id=ctl,path=$ctl,security_model=none" \
  -device virtio-9p-pci,fsdev=ctl,mount_tag=ctl \
  -fsdev "local,id=cwd,path=$cwd,security_model=none,multidevs=remap" \
  -device virtio-9p-pci,fsdev=cwd,mount_tag=cwd \
  </dev/null &
qemu_pid=$!
wait "$qemu_pid"; qemu_status=$?
qemu_pid=''
wait "$out_pid" "$err_pid"
out_pid='' err_pid=''
set -e
t1=$(date +%s.%N)
say "$(awk -v a="$t0" -v b="$t1" -v boot="$(cat "$ctl/booted_s" 2>/dev/null || echo '?')" -v done="$(cat "$ctl/done_s" 2>/dev/null || echo '?')" \
  'BEGIN { printf "guest uptime at the command %ss, at its end %ss; wall %.1fs", boot, done, b - a }')"
if [ "$qemu_status" -eq 124 ]; then echo "vcan-vm: killed after ${limit}s" >&2; exit 124; fi
if [ ! -s "$ctl/status" ]; then
  tail -n 40 "$ctl/console.log" >&2 2>/dev/null || true
  fail "the guest stopped (qemu status $qemu_status) without the command's status; rerun with UPRIGHT_VM_VERBOSE=1"
fi
exit "$(cat "$ctl/status")"
