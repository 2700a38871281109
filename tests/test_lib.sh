# Shared by the shell test scripts (cli_test.sh, outputs_test.sh): source it after setting
# $tmp (a scratch folder). Each check prints "ok   NAME" or "FAIL NAME ..." and counts failures
# in $fails.
fails=0
fail() { echo "FAIL $1"; fails=$((fails+1)); }

# check NAME EXPECTED_STATUS PATTERN -- command...
# EXPECTED_STATUS is a number or "nz" (any non-zero status); PATTERN is an extended regular
# expression that some line of the combined stdout and stderr must match.
check() {
  local name="$1" want="$2" pat="$3"; shift 4
  local out; out=$("$@" 2>&1); local st=$?
  if { [ "$want" = "nz" ] && [ "$st" -eq 0 ]; } || { [ "$want" != "nz" ] && [ "$st" -ne "$want" ]; }; then
    echo "FAIL $name: exit $st, wanted $want"; echo "$out" | head -5; fails=$((fails+1)); return
  fi
  if ! grep -qE -- "$pat" <<<"$out"; then
    echo "FAIL $name: output does not match /$pat/"; echo "$out" | head -5; fails=$((fails+1)); return
  fi
  echo "ok   $name"
}

# check_stderr NAME PATTERN -- command...: fails (non-zero), stdout stays empty, and a line
# of stderr matches PATTERN.
check_stderr() {
  local name="$1" pat="$2"; shift 3
  "$@" >"$tmp/out" 2>"$tmp/err"; local st=$?
  if [ "$st" -eq 0 ]; then fail "$name: exit 0, wanted non-zero"; return; fi
  if [ -s "$tmp/out" ]; then fail "$name: wrote to stdout on failure"; head -3 "$tmp/out"; return; fi
  if ! grep -qE -- "$pat" "$tmp/err"; then
    fail "$name: stderr does not match /$pat/"; head -5 "$tmp/err"; return
  fi
  echo "ok   $name"
}

json_ok() { python3 -c 'import json,sys; json.load(sys.stdin)'; }
# json_get EXPR: evaluates EXPR with d = the JSON document on stdin and prints it.
json_get() { python3 -c "import json,sys; d=json.load(sys.stdin); print($1)"; }

