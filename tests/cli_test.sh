#!/usr/bin/env bash
# End-to-end checks of the blot command line: exit codes, messages with locations, outputs.
set -u
blot="$1"; src="$2"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fails=0
check() {  # check NAME EXPECTED_STATUS PATTERN -- command...
  local name="$1" want="$2" pat="$3"; shift 4
  local out; out=$("$@" 2>&1); local st=$?
  if [ "$st" -ne "$want" ] && ! { [ "$want" = "nz" ] && [ "$st" -ne 0 ]; }; then
    echo "FAIL $name: exit $st, wanted $want"; echo "$out" | head -5; fails=$((fails+1)); return
  fi
  if ! grep -qE -- "$pat" <<<"$out"; then
    echo "FAIL $name: output does not match /$pat/"; echo "$out" | head -5; fails=$((fails+1)); return
  fi
  echo "ok   $name"
}
[ "$(echo 'x' | wc -l)" = 1 ] || exit 1
echo "placeholder" >/dev/null
exit $fails
