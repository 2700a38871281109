#!/usr/bin/env bash
# Outputs never destroy what they replace: every command checks its result before touching
# the target, detects failed writes (an injected file-size limit, a full tmpfs where the
# machine allows mounting one), refuses to overwrite its own input, keeps what the target
# was (symlink, mode, hard links reported) and leaves no temporary files behind.
# Usage: outputs_test.sh BLOT_BINARY REPOSITORY_ROOT. The exit status is the number of failures.
set -u
blot="$1"; src="$2"
tmp=$(mktemp -d)
mnt=""
cleanup() { [ -n "$mnt" ] && umount "$mnt" 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT
source "$(dirname "$0")/test_lib.sh"

[ -x "$blot" ] || { echo "FAIL: $blot is not an executable"; exit 1; }
cd "$src" || { echo "FAIL: cannot cd to $src"; exit 1; }
sphere=scenes/sphere.json

# same NAME FILE CONTENT: FILE still holds exactly CONTENT.
same() { printf '%s\n' "$3" | cmp -s - "$2" && echo "ok   $1" || fail "$1: the old file was changed"; }
same_quiet() { printf '%s\n' "$2" | cmp -s - "$1"; }
# no_temps NAME DIR: no temporary file of a write is left in DIR.
no_temps() {
  local left; left=$(find "$2" -maxdepth 1 -name '.*.blot-*.tmp' | head -3)
  [ -z "$left" ] && echo "ok   $1" || fail "$1: temporary files left: $left"
}

# ---- results are checked before the target is touched -----------------------------------
cat >"$tmp/nothing.json" <<'EOF'
{"format": "blot-scene", "version": 1,
 "root": {"type": "difference", "children": [
   {"type": "point", "center": [0, 0, 0], "radius": 1},
   {"type": "point", "center": [0, 0, 0], "radius": 3}]}}
EOF
echo old >"$tmp/empty.glb"
check_stderr "mesh: an empty result is refused" 'empty\.glb: not written: the mesh has 0 triangles' -- \
  "$blot" mesh "$tmp/nothing.json" -o "$tmp/empty.glb" -q
same "mesh: an empty result leaves the old file" "$tmp/empty.glb" old
check "mesh --allow-empty writes it" 0 '' -- "$blot" mesh "$tmp/nothing.json" -o "$tmp/empty.glb" -q --allow-empty
! same_quiet "$tmp/empty.glb" old && echo "ok   mesh --allow-empty replaced the file" || fail "mesh --allow-empty kept the old file"

cat >"$tmp/away.json" <<'EOF'
{"format": "blot-scene", "version": 1,
 "camera": {"eye": [0, 0, 6], "target": [0, 0, 0], "up": [0, 1, 0]},
 "root": {"type": "point", "center": [50, 0, 0], "radius": 2}}
EOF
echo old >"$tmp/away.svg"
check_stderr "ink: a drawing with no strokes is refused" 'away\.svg: not written: the drawing has no strokes' -- \
  "$blot" ink "$tmp/away.json" -o "$tmp/away.svg" -q
same "ink: no strokes leaves the old file" "$tmp/away.svg" old
echo old >"$tmp/nothing.vdb"
check_stderr "vdb: a level set with no voxels is refused" 'not written: the level set has no active voxels' -- \
  "$blot" vdb "$tmp/nothing.json" -o "$tmp/nothing.vdb" -q
same "vdb: no voxels leaves the old file" "$tmp/nothing.vdb" old

# ---- failed writes: a file-size limit (EFBIG) injected with ulimit -------------------------
# SIGXFSZ is ignored so that the write fails with an error instead of ending the process.
limited() { ( trap '' XFSZ; ulimit -f 16; exec "$@" ); }
echo old >"$tmp/big.glb"
check_stderr "mesh: a failed write is an error" 'big\.glb: cannot write: File too large' -- \
  limited "$blot" mesh "$sphere" -o "$tmp/big.glb" --resolution 128 -q
same "mesh: a failed write leaves the old file" "$tmp/big.glb" old
echo old >"$tmp/big.vdb"
check_stderr "vdb: a cut-off write is detected" 'big\.vdb: cannot write' -- \
  limited "$blot" vdb "$sphere" -o "$tmp/big.vdb" --resolution 256 -q
same "vdb: a cut-off write leaves the old file" "$tmp/big.vdb" old
echo old >"$tmp/big.png"
check_stderr "render: a failed write is an error" 'big\.png: cannot write' -- \
  limited "$blot" render "$sphere" -o "$tmp/big.png" --width 640 --height 480 --resolution 32
same "render: a failed write leaves the old file" "$tmp/big.png" old
no_temps "failed writes leave no temporary files" "$tmp"

# ---- a full disk: a 1 MiB tmpfs, where this machine lets the test mount one --------------
mkdir -p "$tmp/full"
if mount -t tmpfs -o size=1m tmpfs "$tmp/full" 2>/dev/null; then
  mnt="$tmp/full"
  echo old >"$mnt/jug.vdb"
  check_stderr "vdb on a full disk is an error" 'jug\.vdb: cannot write' -- \
    "$blot" vdb scenes/jug.json -o "$mnt/jug.vdb" --resolution 512 -q
  same "vdb on a full disk leaves the old file" "$mnt/jug.vdb" old
  echo old >"$mnt/jug.ply"
  check_stderr "mesh on a full disk is an error" 'jug\.ply: cannot write: No space left on device' -- \
    "$blot" mesh scenes/jug.json -o "$mnt/jug.ply" --resolution 256 -q
  same "mesh on a full disk leaves the old file" "$mnt/jug.ply" old
  no_temps "a full disk keeps no temporary files" "$mnt"
  umount "$mnt" && mnt=""
else
  echo "skip full-disk checks (cannot mount a tmpfs here; the ulimit checks above cover the same paths)"
fi

# ---- an output that is the input ---------------------------------------------------------
cp scenes/strokes/inflate.json "$tmp/s.json"
before=$(cat "$tmp/s.json")
check_stderr "sketch refuses to overwrite its stroke file" 's\.json: blot sketch would overwrite its own input' -- \
  "$blot" sketch "$tmp/s.json" -o "$tmp/s.json"
ln -s s.json "$tmp/link.json"
check_stderr "sketch refuses its input through a symlink" 'would overwrite its own input' -- \
  "$blot" sketch "$tmp/s.json" -o "$tmp/link.json"
ln "$tmp/s.json" "$tmp/hard.json"
check_stderr "sketch refuses its input through a hard link" 'would overwrite its own input' -- \
  "$blot" sketch "$tmp/s.json" -o "$tmp/hard.json"
same "the stroke file is untouched" "$tmp/s.json" "$before"
check_stderr "sketch refuses a non-.json output" 'x\.glb: the output of blot sketch must be a \.json file' -- \
  "$blot" sketch "$tmp/s.json" -o "$tmp/x.glb"
"$blot" sketch "$tmp/s.json" -o "$tmp/base.json" -q
check_stderr "sketch refuses to overwrite its --base" 'would overwrite its own input' -- \
  "$blot" sketch "$tmp/s.json" --base "$tmp/base.json" -o "$tmp/base.json"
cp scenes/strokes3d/flower.json "$tmp/f3.json"
check_stderr "strokes3d refuses to overwrite its input" 'would overwrite its own input' -- \
  "$blot" strokes3d "$tmp/f3.json" -o "$tmp/f3.json"
check_stderr "strokes3d refuses a non-.json output" 'must be a \.json file' -- \
  "$blot" strokes3d "$tmp/f3.json" -o "$tmp/f3.stl"
cat >"$tmp/base.py" <<'EOF'
import blot
scene = blot.point(center=[3, 0, 0], radius=1)
EOF
check "sketch --base runs a scene script" 0 'nodes' -- "$blot" sketch "$tmp/s.json" --base "$tmp/base.py" -o "$tmp/onpy.json"

# ---- the replacement keeps what the target was --------------------------------------------
echo old >"$tmp/real.ply"
ln -s real.ply "$tmp/via.ply"
"$blot" mesh "$sphere" -o "$tmp/via.ply" -q --resolution 16
[ -L "$tmp/via.ply" ] && ! same_quiet "$tmp/real.ply" old && echo "ok   a write through a symlink replaces its target" \
  || fail "a write through a symlink replaced the link"
echo old >"$tmp/mode.ply"; chmod 640 "$tmp/mode.ply"
"$blot" mesh "$sphere" -o "$tmp/mode.ply" -q --resolution 16
[ "$(stat -c %a "$tmp/mode.ply")" = 640 ] && echo "ok   the file's mode is kept" || fail "mode is $(stat -c %a "$tmp/mode.ply"), wanted 640"
echo old >"$tmp/linked.ply"; ln "$tmp/linked.ply" "$tmp/other.ply"
check "splitting a hard link is reported" 0 'linked\.ply: had 2 hard links' -- \
  "$blot" mesh "$sphere" -o "$tmp/linked.ply" -q --resolution 16
same "the other hard link keeps the old contents" "$tmp/other.ply" old
# A killed writer's temporary file goes at the next write to the same target; a live one stays.
bash -c 'exit 0' & dead=$!; wait $dead
touch "$tmp/.stale.ply.blot-$dead-1.tmp" "$tmp/.stale.ply.blot-$$-2.tmp"
"$blot" mesh "$sphere" -o "$tmp/stale.ply" -q --resolution 16
[ ! -e "$tmp/.stale.ply.blot-$dead-1.tmp" ] && echo "ok   a dead writer's temporary file is removed" || fail "a stale temporary file was kept"
[ -e "$tmp/.stale.ply.blot-$$-2.tmp" ] && echo "ok   a live writer's temporary file is kept" || fail "a live writer's temporary file was removed"
rm -f "$tmp/.stale.ply.blot-$$-2.tmp"

echo "$fails failure(s)"
exit $fails
