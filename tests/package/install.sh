#!/usr/bin/env bash
# The Debian package on a clean Debian 12: `apt-get install ./tcestd_VERSION_ARCH.deb` in a
# minimal root made by debootstrap (the runtime libraries come from the mirror), the files in
# place, `tcestd check-config /etc/tcestd/example_4wd.yaml` in it, `systemd-analyze verify
# --root=` on the instance tcestd@can0.service, then `apt-get purge` (with the learned state an
# instance would have left) and `autoremove --purge`: the root's files must be those it had
# before the install, nothing of tcestd left.
# usage: install.sh DEB_DIR      (the folder scripts/package wrote)
#        install.sh --root-only  (only make the cached root)
# The pristine root (minbase and systemd) is made once and kept as a tar file in $TCESTD_TEST_CACHE (default
# /var/cache/tcestd-test), where later runs and CI reuse it. Needs root (chroot): without it
# the test says so and exits 77, which ctest and scripts/test report as skipped, not passed.
set -euo pipefail
fail() { echo "FAIL: $*" >&2; exit 1; }
if [ "$(id -u)" -ne 0 ]; then
  echo "package install test: needs root (debootstrap, chroot); skipped, not passed" >&2
  exit 77
fi
cache=${TCESTD_TEST_CACHE:-/var/cache/tcestd-test}
mirror=${TCESTD_TEST_MIRROR:-http://deb.debian.org/debian}
# minbase with systemd: the units systemd-analyze verify resolves (sysinit.target, ...) are
# those of a systemd machine, where the unit runs.
pristine=$cache/bookworm-minbase-systemd.tar

make_root() {
  [ -f "$pristine" ] && return
  mkdir -p "$cache"
  local dir
  dir=$(mktemp -d "$cache/debootstrap.XXXXXX")
  echo "package install test: debootstrap --variant=minbase --include=systemd bookworm (once, cached in $cache)" >&2
  debootstrap --variant=minbase --include=systemd bookworm "$dir" "$mirror" >"$cache/debootstrap.log" 2>&1 ||
    { tail -20 "$cache/debootstrap.log" >&2; rm -rf "$dir"; fail "debootstrap"; }
  cp /etc/resolv.conf "$dir/etc/resolv.conf"
  chroot "$dir" apt-get update -qq >>"$cache/debootstrap.log" 2>&1 ||
    { rm -rf "$dir"; fail "apt-get update in the root"; }
  tar -C "$dir" -cf "$pristine.tmp" . && mv "$pristine.tmp" "$pristine"
  rm -rf "$dir"
}

make_root
[ "${1:-}" = --root-only ] && exit 0
debs=$(cd "${1:?usage: install.sh DEB_DIR}" && pwd)
arch=$(dpkg --print-architecture)
deb=$(ls "$debs"/tcestd_*_"$arch".deb 2>/dev/null | head -1)
[ -n "$deb" ] || fail "no tcestd_*_$arch.deb in $debs (scripts/package makes it)"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root=$work/root
mkdir "$root"
tar -C "$root" -xf "$pristine"
cp /etc/resolv.conf "$root/etc/resolv.conf"
# Every file of the root but apt's and dpkg's own records, caches and logs (the installed
# package list is checked by dpkg-query below) and /tmp.
files() {
  (cd "$root" && find . \( -path ./proc -o -path ./sys -o -path ./dev -o -path ./tmp -o -path ./var/cache \
      -o -path ./var/lib/apt -o -path ./var/lib/dpkg -o -path ./var/log -o -path ./run \) -prune -o -print) |
    grep -v -E '^\./etc/ld\.so\.cache$' | LC_ALL=C sort
}
files >"$work/before"

cp "$deb" "$root/tmp/"
# The cached root's package lists are as old as the cache: the archive drops the versions they
# name at its next point release, so every run reads the lists again.
chroot "$root" apt-get update -qq >"$work/update.log" 2>&1 || { cat "$work/update.log"; fail "apt-get update in the root"; }
DEBIAN_FRONTEND=noninteractive chroot "$root" apt-get install -y -qq --no-install-recommends \
  "/tmp/$(basename "$deb")" >"$work/apt.log" 2>&1 || { cat "$work/apt.log"; fail "apt-get install"; }
for f in /usr/bin/tcestd /lib/systemd/system/tcestd@.service /etc/tcestd/example_4wd.yaml \
         /etc/tcestd/example_4wd.dbc /usr/share/doc/tcestd/examples/80-tcestd-can.network \
         /usr/share/doc/tcestd/examples/80-tcestd-vcan.netdev /usr/share/doc/tcestd/live.md \
         /usr/share/doc/tcestd/copyright /usr/share/man/man1/tcestd.1.gz \
         /usr/share/man/man1/tcestd-run.1.gz /usr/share/man/man1/tcestd-check-config.1.gz; do
  [ -e "$root$f" ] || fail "not installed: $f"
done
# The example configuration is a conffile: an administrator's edit survives an upgrade.
chroot "$root" dpkg-query -W -f='${Conffiles}\n' tcestd | grep -q ' /etc/tcestd/example_4wd.yaml ' ||
  fail "/etc/tcestd/example_4wd.yaml is not a conffile"
chroot "$root" tcestd check-config /etc/tcestd/example_4wd.yaml >"$work/check.log" 2>&1 ||
  { cat "$work/check.log"; fail "tcestd check-config /etc/tcestd/example_4wd.yaml in the root"; }
chroot "$root" tcestd version | grep -qx "tcestd $(dpkg-deb -f "$deb" Version)" ||
  fail "tcestd version is not the package's $(dpkg-deb -f "$deb" Version)"

# The unit as systemd reads it from the root: the instance of the template, its binary there.
# The device it binds to exists only on a vehicle; everything else must verify clean (the
# root has systemd, but no running manager: its bus is not there either).
out=$(systemd-analyze verify --root="$root" tcestd@can0.service 2>&1) || true
echo "$out" | grep -v -E 'sys-subsystem-net-devices-can0\.device|^$' | grep . &&
  fail "systemd-analyze verify --root tcestd@can0.service: $out"
# The same command must catch a unit that does not verify: its binary taken away.
mv "$root/usr/bin/tcestd" "$work/tcestd"
systemd-analyze verify --root="$root" tcestd@can0.service >/dev/null 2>&1 &&
  fail "systemd-analyze verify --root passes a unit whose binary is missing"
mv "$work/tcestd" "$root/usr/bin/tcestd"

# What a running instance leaves: its learned state (DynamicUser=: under /var/lib/private,
# /var/lib/tcestd a link to it), which the purge removes (debian/tcestd.postrm).
mkdir -p "$root/var/lib/private/tcestd/can0"
echo state >"$root/var/lib/private/tcestd/can0/learned.state"
ln -s private/tcestd "$root/var/lib/tcestd"
DEBIAN_FRONTEND=noninteractive chroot "$root" apt-get purge -y -qq tcestd >>"$work/apt.log" 2>&1 ||
  { cat "$work/apt.log"; fail "apt-get purge tcestd"; }
DEBIAN_FRONTEND=noninteractive chroot "$root" apt-get autoremove --purge -y -qq >>"$work/apt.log" 2>&1 ||
  { cat "$work/apt.log"; fail "apt-get autoremove --purge"; }
chroot "$root" dpkg-query -W tcestd >/dev/null 2>&1 && fail "tcestd still known to dpkg after purge"
ls "$root/var/lib/dpkg/info/" | grep -q '^tcestd\.' && fail "dpkg info files of tcestd left"
rm -f "$root/tmp/$(basename "$deb")"
files >"$work/after"
if ! diff "$work/before" "$work/after" >"$work/diff"; then
  cat "$work/diff" >&2
  fail "the root's files after purge differ from before the install"
fi
echo "package install: $(basename "$deb") installed, check-config and systemd-analyze verify passed, purged without a trace"
