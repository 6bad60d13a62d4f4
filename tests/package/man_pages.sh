#!/usr/bin/env bash
# The man pages of the build (man/): tcestd(1) and one page per command of `tcestd --help`,
# each naming its command in its synopsis, and `man --warnings` silent on every page (lintian
# runs the same check on the package).
# usage: man_pages.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
pages=$build/man/pages
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -f "$pages/tcestd.1" ] || fail "no $pages/tcestd.1 (help2man missing at configure time?)"
commands=$("$src/man/help-page" "$build/daemon/tcestd" --list)
[ "$(echo "$commands" | wc -l)" -ge 8 ] || fail "commands in tcestd --help: $commands"
for cmd in $commands; do
  page=$pages/tcestd-$cmd.1
  [ -f "$page" ] || fail "no page for '$cmd'"
  MANWIDTH=200 man -l "$page" 2>/dev/null | sed -n '/^SYNOPSIS/,/^DESCRIPTION/p' | tr -s ' ' | grep -q "tcestd $cmd" ||
    fail "$page: no 'tcestd $cmd' in its synopsis"
  grep -q "tcestd-$cmd(1)" <(MANWIDTH=200 man -l "$pages/tcestd.1" 2>/dev/null) || fail "tcestd(1) does not list tcestd-$cmd(1)"
done
for page in "$pages"/*.1; do
  warnings=$(LC_ALL=C.UTF-8 MANWIDTH=80 man --warnings -E UTF-8 -l -Tutf8 -Z "$page" 2>&1 >/dev/null)
  [ -z "$warnings" ] || fail "man --warnings $page: $warnings"
done
echo "man pages: tcestd(1) and $(echo "$commands" | wc -l) command pages, no warnings"
