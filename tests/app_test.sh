#!/usr/bin/env bash
# End-to-end tests of the interactive modeler under a virtual X display (xvfb-run; Mesa's
# llvmpipe gives the OpenGL context): sessions and stroke files are replayed through the
# app's input path, and the saved scenes and screenshots are checked.
# Usage: app_test.sh BLOT_BINARY REPOSITORY_ROOT CASE
#   CASE: strokes | relief | session | edit | operators | holes | script | script_run | draw | record | recovery | windows |
#         stream | replay_ends | headless | errors
# The exit status is the number of failures; 77 (skipped) only when xvfb-run is missing.
set -u
blot="$1"; src="$2"; case="$3"

if [ -z "${BLOT_IN_XVFB:-}" ] && [ "$case" != headless ] && [ "$case" != errors ]; then
  if ! command -v xvfb-run >/dev/null; then
    echo "SKIP: xvfb-run is not installed (scripts/install-deps.sh installs it)"; exit 77
  fi
  # A screen larger than the 1280x800 sessions; a random first display number so that
  # parallel tests do not race for the same one.
  exec xvfb-run -a -n $((100 + RANDOM % 800)) -s "-screen 0 1920x1080x24" env BLOT_IN_XVFB=1 "$0" "$@"
fi

tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
# Recovery files of runs without --recovery-file go to a state folder of the test's own.
export XDG_STATE_HOME="$tmp/state"
fails=0
fail() { echo "FAIL $1"; fails=$((fails+1)); }
ok() { echo "ok   $1"; }
# Mesa, X and GLFW keep some allocations to the end; under AddressSanitizer they are not ours.
export LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=$src/tests/lsan.supp:print_suppressions=0"
# Mesa also unloads its driver (dlclose) before the leak check runs, so what the driver keeps
# shows up from "<unknown module>" and no suppression can name it: the modeler's runs check
# memory errors, not leaks (the libraries' leaks are checked by the unit tests).
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
cd "$tmp" || exit 1
strokes="$src/scenes/strokes"
sessions="$src/tests/app/sessions"
check_png() { python3 "$src/tests/app/check_png.py" "$@"; }
# same_scene A B: the two scene files hold the same document (as JSON values).
same_scene() { python3 -c 'import json,sys; sys.exit(json.load(open(sys.argv[1])) != json.load(open(sys.argv[2])))' "$1" "$2"; }
# same_tree A B: the same root (a replay whose strokes carry their own cameras leaves the app
# at the last stroke's camera, where blot sketch keeps the file's view camera).
same_tree() { python3 -c 'import json,sys; sys.exit(json.load(open(sys.argv[1]))["root"] != json.load(open(sys.argv[2]))["root"])' "$1" "$2"; }
# by_type SCENE: "type=count ..." of `blot info --json`, sorted.
by_type() { "$blot" info "$1" --json | python3 -c 'import json,sys; d=json.load(sys.stdin); print(" ".join("%s=%d" % kv for kv in sorted(d["by_type"].items())))'; }
# replay NAME ARGS...: runs the modeler, its output in NAME.log; fails on a non-zero exit.
replay() {
  local name="$1"; shift
  # (A coarse mesh: Mesa's software rasterizer draws it faster; the scene is the same.)
  # (The status is taken right after the run: inside `if ! ...; then` it would be the `!`'s.)
  local status=0
  timeout 60 "$blot" --recovery-file "$tmp/$name.recovery.json" --resolution 64 "$@" >"$tmp/$name.log" 2>&1 || status=$?
  if [ "$status" -ne 0 ]; then
    fail "$name: exit status $status"; tail -5 "$tmp/$name.log"; return 1
  fi
}
# Background runs: start_bg NAME ARGS... runs the modeler with its stdout through a FIFO;
# wait_line NAME REGEX reads its lines (kept in NAME.out) until one matches (BASH_REMATCH
# holds the groups), at most 60 s of silence; stop_bg NAME SIGNAL signals it, reads the rest
# and sets bg_status. The tests wait for the lines the modeler prints ("autosaved ...",
# "recording: ...") instead of sleeping.
declare -A bg_pid bg_fd
start_bg() {
  local name="$1"; shift
  rm -f "$name.fifo" "$name.out"; mkfifo "$name.fifo"
  "$blot" --resolution 64 "$@" >"$name.fifo" 2>"$name.err" &
  bg_pid[$name]=$!
  local fd; exec {fd}<"$name.fifo"; bg_fd[$name]=$fd
}
wait_line() {
  local name="$1" pat="$2" line
  while IFS= read -r -t 60 -u "${bg_fd[$name]}" line; do
    echo "$line" >>"$name.out"
    [[ $line =~ $pat ]] && return 0
  done
  return 1
}
stop_bg() {
  local name="$1" sig="$2"
  local fd="${bg_fd[$name]}"
  kill -"$sig" "${bg_pid[$name]}" 2>/dev/null
  # The rest of its output until it exits (bounded: a process that ignores the signal is killed).
  timeout 60 cat <&"$fd" >>"$name.out" || kill -KILL "${bg_pid[$name]}" 2>/dev/null
  bg_status=0; wait "${bg_pid[$name]}" 2>/dev/null || bg_status=$?
  exec {fd}<&-
}
# A model pixel at the middle of a stroke's box (stroke i of a stroke file).
stroke_centre() {
  python3 -c 'import json,sys; s=json.load(open(sys.argv[1]))["strokes"][int(sys.argv[2])]["points"]
xs=[p[0] for p in s]; ys=[p[1] for p in s]; print("%d,%d" % ((min(xs)+max(xs))/2, (min(ys)+max(ys))/2))' "$1" "$2"
}
# Background pixels of a 1280x800 window: the canvas's corners (between the tree panel, the
# navigation column, the menu bar and the status line).
corners="bg:240,40 bg:1090,40 bg:240,760 bg:1090,760"

case "$case" in
strokes)
  # Stroke files replayed in the app (each stroke drawn, its action chosen by crossing its
  # menu target) give exactly the scene `blot sketch` makes from them.
  for f in inflate blend cut inflate_hole fish_fin; do
    "$blot" sketch "$strokes/$f.json" -o "ref_$f.json" -q || { fail "blot sketch $f"; continue; }
    extra=(); [ "$f" = inflate ] && extra=(--screenshot inflate.png)
    replay "$f" --replay "$strokes/$f.json" --save "app_$f.json" "${extra[@]}" || continue
    same=same_scene; [ "$f" = fish_fin ] && same=same_tree
    if $same "ref_$f.json" "app_$f.json"; then ok "replay of $f.json saves the scene blot sketch makes"
    else fail "replay of $f.json: the saved scene differs from blot sketch's"; fi
  done
  # The screenshot: the two inflations where their strokes were drawn, background around.
  if [ -f inflate.png ]; then
    check_png inflate.png 1280 800 $corners bg:680,400 "model:$(stroke_centre "$strokes/inflate.json" 0)" \
      "model:$(stroke_centre "$strokes/inflate.json" 1)" && ok "inflate screenshot: model and background pixels" \
      || fail "inflate screenshot"
  fi
  ;;
session)
  # A recorded session (pointer events and UI actions only: strokes drawn, menu targets
  # crossed, the Undo button tapped, an orbit drag) and the session it was recorded from.
  for s in inflate_blend_cut_undo.recorded inflate_blend_cut_undo; do
    rm -f after_cut.json
    replay "$s" --replay "$sessions/$s.json" --save "$s.scene.json" --screenshot "$s.png" || continue
    t=$(by_type after_cut.json 2>/dev/null); want="blend=1 difference=1 inflation=2 sweep=1"
    [ "$t" = "$want" ] && ok "$s: inflate, blend and cut (saved mid-session)" || fail "$s: after the cut: '$t', wanted '$want'"
    t=$(by_type "$s.scene.json"); want="blend=1 inflation=2"
    [ "$t" = "$want" ] && ok "$s: the cut undone" || fail "$s: at the end: '$t', wanted '$want'"
    eye=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["camera"]["eye"][0] < -1)' "$s.scene.json")
    [ "$eye" = True ] && ok "$s: the orbit drag turned the camera" || fail "$s: the camera did not orbit"
    check_png "$s.png" 1280 800 $corners model:640,470 model:640,180 && ok "$s: screenshot" || fail "$s: screenshot"
  done
  # Record a replay, replay the recording: the same scene.
  replay rerecord --replay "$strokes/blend.json" --record rec.json --save first.json &&
    replay rereplay --replay rec.json --save second.json &&
    { same_scene first.json second.json && ok "a recording replays to the same scene" || fail "a recording replays differently"; }
  python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); t={e["type"] for e in d["events"]}; sys.exit(d["format"] != "blot-session" or "stroke" in t or not {"press","move","release","ui"} <= t)' rec.json \
    && ok "the recording holds pointer events and UI actions" || fail "the recording's events"
  # View > Fit on the largest part the scene format allows (a radius-1e6 point at 1e6), then
  # zooming far out: the camera stays in the range scene files accept, so the save loads back.
  printf '{"format": "blot-scene", "version": 1, "root": {"type": "point", "center": [1e6, 0, 0], "radius": 1e6}}\n' >huge.json
  printf '{"format": "blot-session", "version": 1, "view": {"width": 800, "height": 600}, "events": [\n  {"type": "ui", "action": "view", "view": "fit"}, {"type": "ui", "action": "zoom", "factor": 0.001}]}\n' >fitfar.json
  replay fitfar huge.json --replay fitfar.json --save fitfar.scene.json &&
    { "$blot" info fitfar.scene.json >/dev/null 2>fitfar.err && ok "Fit and zoom out on a radius-1e6 part: the saved scene loads" \
        || fail "the fitted scene does not load: $(cat fitfar.err)"; }
  ;;
edit)
  # Canvas edits and exports (select_move_scribble_export.json): two shapes; a tap selects the
  # left one, its handle drags it 100 px right and 60 px up (one undo step), a scribble over
  # the right one deletes it, and File > Export writes the mesh, an image and an ink drawing.
  s=select_move_scribble_export
  if replay "$s" --replay "$sessions/$s.json" --save final.json --screenshot "$s.png"; then
    # translate NAME SCENE: the named node's translation, "none" without a transform.
    translate() { python3 -c 'import json,sys
def walk(n):
    if isinstance(n, dict):
        if n.get("name") == sys.argv[1]: return n
        for c in n.get("children", []) + ([n["child"]] if "child" in n else []):
            r = walk(c)
            if r: return r
d = json.load(open(sys.argv[2])); n = walk(d["root"])
print("none" if n is None or "transform" not in n else " ".join("%.2f" % v for v in n["transform"]["translate"]))' "$1" "$2"; }
    moved=$(translate left moved.json)
    python3 -c 'import sys; x, y, z = map(float, sys.argv[1:4]); sys.exit(not (0.35 < x < 0.6 and 0.2 < y < 0.36 and abs(z) < 0.05))' $moved \
      && ok "tap to select, drag the handle: moved by ($moved) in the view plane" || fail "the drag moved the shape by '$moved'"
    [ "$(translate left undone.json)" = none ] && ok "one undo takes the whole drag back" || fail "after one undo: $(translate left undone.json)"
    t=$(by_type final.json); [ "$t" = "inflation=1 union=1" ] && ok "the scribble deleted the right shape" || fail "after the scribble: '$t'"
    [ "$(translate left final.json)" = "$moved" ] && ok "redo brings the move back" || fail "after redo: $(translate left final.json)"
    check_png "$s.png" 1280 800 $corners model:620,430 model:680,430 bg:860,420 bg:420,420 && ok "$s: screenshot (moved, deleted)" || fail "$s: screenshot"
    head -c 3 model.ply | grep -q ply && ok "export: the mesh (model.ply)" || fail "export: no mesh"
    check_png model.png 1280 800 bg:860,420 bg:420,420 && ok "export: the rendered image (model.png)" || fail "export: the image"
    [ "$(od -An -tx1 -j25 -N1 model_clear.png | tr -d ' ')" = 06 ] && ok "export: a transparent image is RGBA (model_clear.png)" || fail "export: the transparent image"
    grep -q "<svg" model_ink.svg && grep -q "<path\|<polyline" model_ink.svg && ok "export: the pen-and-ink drawing (model_ink.svg)" || fail "export: the ink drawing"
  fi
  # The rotate and scale knobs (rotate_scale.json): a wide bar turned a quarter turn clockwise
  # about the view axis through its centre, then scaled 1.5 times about it; undo, redo.
  if replay rs --replay "$sessions/rotate_scale.json" --save rs_final.json; then
    rs() { python3 -c 'import json,sys; t = json.load(open(sys.argv[1]))["root"].get("transform", {}); r = t.get("rotate", {})
s = t.get("scale", 1); s = s[0] if isinstance(s, list) else s
print("%.0f %.0f %.0f %.0f %.2f" % (*r.get("axis", [0, 0, 0]), r.get("angle", 0), s))' "$1"; }
    extent() { "$blot" info "$1" --json | python3 -c 'import json,sys; b = json.load(sys.stdin)["bounds"]; print("%.2f %.2f" % (b["max"][0] - b["min"][0], b["max"][1] - b["min"][1]))'; }
    r=$(rs rotated.json); e=$(extent rotated.json)
    python3 -c 'import sys; a = sys.argv[1].split(); w, h = map(float, sys.argv[2].split()); sys.exit(not (a[:3] == ["0", "0", "-1"] and abs(float(a[3]) - 90) <= 3 and h > 1.8 * w))' "$r" "$e" \
      && ok "rotate knob: a quarter turn about the view axis (axis, angle, scale: $r; now tall: $e)" || fail "rotate knob: '$r', extent '$e'"
    s1=$(rs scaled.json); e1=$(extent scaled.json)
    python3 -c 'import sys; s = float(sys.argv[1].split()[4]); w0, h0 = map(float, sys.argv[2].split()); w1, h1 = map(float, sys.argv[3].split()); sys.exit(not (abs(s - 1.5) < 0.05 and abs(h1 / h0 - 1.5) < 0.05))' "$s1" "$e" "$e1" \
      && ok "scale knob: 1.5 times about the centre ($s1)" || fail "scale knob: '$s1', extents '$e' -> '$e1'"
    [ "$(rs unscaled.json)" = "$r" ] && [ "$(rs rs_final.json)" = "$s1" ] && ok "the scale is one undo step; redo restores it" || fail "undo/redo of the scale"
  fi
  # Parameter bars (param_bars.json on tests/app/ricci_pair.json): a tap on one point of a
  # Ricci pair, its radius bar dragged 83 px right (twice the radius), undone; then the
  # blend's strength bar (the exponent n, doubled).
  cp "$src/tests/app/ricci_pair.json" .
  if replay bars --replay "$sessions/param_bars.json"; then
    pair() { python3 -c 'import json,sys; r = json.load(open(sys.argv[1]))["root"]; print("n=%.2f left=%.2f right=%.2f" % (r.get("n", 2), r["children"][0].get("radius", 1), r["children"][1].get("radius", 1)))' "$1"; }
    [ "$(pair bar_radius.json)" = "n=2.00 left=2.00 right=1.00" ] && ok "radius bar: the tapped point's radius doubled ($(pair bar_radius.json))" || fail "radius bar: $(pair bar_radius.json)"
    [ "$(pair bar_undone.json)" = "n=2.00 left=1.00 right=1.00" ] && ok "radius bar: one undo step" || fail "radius bar undo: $(pair bar_undone.json)"
    [ "$(pair bar_n.json)" = "n=3.99 left=1.00 right=1.00" ] && ok "blend strength bar: the Ricci exponent doubled ($(pair bar_n.json))" || fail "strength bar: $(pair bar_n.json)"
  fi
  # A radius bar dragged 2600 px (e^21.7 times): the radius stops at its largest valid value,
  # 1e6, without an error (param_bar_limit.json); one undo step back.
  if replay barlimit --replay "$sessions/param_bar_limit.json"; then
    [ "$(pair bar_far.json)" = "n=2.00 left=1000000.00 right=1.00" ] && ok "a long bar drag stops at the parameter's limit ($(pair bar_far.json))" || fail "long bar drag: $(pair bar_far.json)"
    [ "$(pair bar_far_undone.json)" = "n=2.00 left=1.00 right=1.00" ] && ok "the long drag is one undo step" || fail "long bar drag undo: $(pair bar_far_undone.json)"
  fi
  # Oversketching (oversketch.json): a ball selected by a tap; an open stroke from its contour
  # at 60 degrees out to 180 px and back to the contour at -60 replaces the right side.
  if replay os --replay "$sessions/oversketch.json"; then
    ext() { "$blot" info "$1" --json | python3 -c 'import json,sys; b = json.load(sys.stdin)["bounds"]; print(" ".join("%.2f" % (b["max"][i] - b["min"][i]) for i in range(3)))'; }
    b=$(ext os_before.json); a=$(ext os_after.json)
    python3 -c 'import sys; b = list(map(float, sys.argv[1].split())); a = list(map(float, sys.argv[2].split())); sys.exit(not (a[0] > b[0] + 0.2 and abs(a[1] - b[1]) < 0.05))' "$b" "$a" \
      && ok "oversketch: the right side pushed out (extent $b -> $a)" || fail "oversketch: extent $b -> $a"
    same_scene os_before.json os_undone.json && ok "oversketch: one undo step restores the curve" || fail "oversketch: undo"
    [ "$(by_type os_after.json)" = "inflation=1" ] && ok "oversketch: edits the part, adds nothing" || fail "oversketch: $(by_type os_after.json)"
  fi
  # The same strokes with the ball drawn as a relief: its boundary is oversketched alike.
  if replay ros --replay "$sessions/oversketch_relief.json"; then
    b=$(ext ros_before.json); a=$(ext ros_after.json)
    python3 -c 'import sys; b = list(map(float, sys.argv[1].split())); a = list(map(float, sys.argv[2].split())); sys.exit(not (a[0] > b[0] + 0.2 and abs(a[1] - b[1]) < 0.05))' "$b" "$a" \
      && ok "oversketch: a relief's boundary pushed out (extent $b -> $a)" || fail "relief oversketch: extent $b -> $a"
    same_scene ros_before.json ros_undone.json && ok "oversketch: one undo step restores the relief" || fail "relief oversketch: undo"
    [ "$(by_type ros_after.json)" = "relief=1" ] && ok "oversketch: edits the relief, adds nothing" || fail "relief oversketch: $(by_type ros_after.json)"
  fi
  ;;
operators)
  # Changing an operator's type (operator_type.json on tests/app/blend_pair.json): the blend
  # becomes a union (one undo step, redone), then a plain blend's strength bar makes it a
  # Ricci blend with n doubled from 1, and one undo takes that back.
  cp "$src/tests/app/blend_pair.json" .
  if replay optype --replay "$sessions/operator_type.json"; then
    # op SCENE: the root's type, name, strength and its children's names in order.
    op() { python3 -c 'import json,sys; r = json.load(open(sys.argv[1]))["root"]
print(r["type"], r.get("name"), "n=%.2f" % r.get("n", 0), ",".join(c.get("name", "?") for c in r["children"]))' "$1"; }
    t=$(by_type op_union.json); [ "$t" = "point=2 union=1" ] && ok "set-type: the blend is a union ($t)" || fail "set-type: '$t'"
    [ "$(op op_union.json)" = "union pair n=0.00 left,right" ] && ok "set-type: name and children kept, in order" || fail "set-type: $(op op_union.json)"
    t=$(by_type op_undone.json); [ "$t" = "blend=1 point=2" ] && ok "set-type: one undo step ($t)" || fail "set-type undo: '$t'"
    same_scene op_union.json op_redone.json && ok "set-type: redo" || fail "set-type: redo differs"
    t=$(by_type op_strength.json); [ "$t" = "point=2 ricci=1" ] && [ "$(op op_strength.json)" = "ricci pair n=2.00 left,right" ] \
      && ok "a plain blend's strength bar: now a Ricci blend, n doubled from 1 ($(op op_strength.json))" || fail "strength bar on a blend: '$t', $(op op_strength.json)"
    same_scene op_undone.json op_strength_undone.json && ok "the strength bar's conversion and drag are one undo step" || fail "strength bar undo"
  fi
  # A set-type on a primitive: a located error, the tree unchanged, exit status 1.
  printf '{"format": "blot-session", "version": 1, "view": {"width": 1280, "height": 800}, "events": [\n  {"type": "ui", "action": "open", "path": "blend_pair.json"},\n  {"type": "ui", "action": "set-type", "node": 2, "value": "union"}]}\n' >badtype.json
  if timeout 60 "$blot" --recovery-file "$tmp/bt.json" --replay badtype.json --save bt.json >bt.log 2>&1; then fail "set-type on a point: exit 0"
  else grep -q "badtype.json:3:3: #2 is a point: only the type of an operator" bt.log && [ "$(by_type bt.json)" = "blend=1 point=2" ] \
    && ok "set-type on a point: a located error, nothing changed" || fail "set-type on a point: $(head -2 bt.log), $(by_type bt.json)"; fi
  # The blend bar right after a blend stroke (blend_bar.json): at the canvas's foot, dragged
  # 200 px right it makes the blend a Ricci blend of n = e^(200/120) = 5.29; one undo.
  if replay blend_bar --replay "$sessions/blend_bar.json"; then
    ops() { python3 -c 'import json,sys
def walk(n):
    yield n
    for c in n.get("children", []): yield from walk(c)
print(" ".join("%s:%.2f" % (n["type"], n.get("n", 0)) for n in walk(json.load(open(sys.argv[1]))["root"]) if n["type"] in ("blend", "ricci")))' "$1"; }
    got="$(ops bb_sum.json) $(ops bb_ricci.json) $(ops bb_undone.json)"
    [ "$got" = "blend:0.00 ricci:5.29 blend:0.00" ] && ok "blend bar after a blend stroke: the sum blend to a Ricci blend, undone" || fail "blend bar: '$got'"
  fi
  ;;
holes)
  # Selecting a hole (hole_select.json): a body with two overlapping holes cut through it; a
  # tap inside hole A (where the ray looks through material its cutter removed) selects that
  # cutter, whose handle drags it 40 px up and whose length bar doubles its length.
  if replay holes --replay "$sessions/hole_select.json"; then
    # cutters SCENE: the difference's children, "name:ty,tz:length" each (no transform: 0,0).
    cutters() { python3 -c 'import json,sys
def walk(n):
    if n.get("type") == "difference": return n
    for c in n.get("children", []):
        r = walk(c)
        if r: return r
d = walk(json.load(open(sys.argv[1]))["root"])
out = []
for c in d["children"]:
    t = c.get("transform", {}).get("translate", [0, 0, 0])
    out.append("%s:%.2f,%.2f:%.2f" % (c.get("name"), t[1], t[2], c.get("length", 0)))
print(" ".join(out))' "$1"; }
    t=$(by_type holes_before.json); [ "$t" = "difference=1 inflation=1 sweep=2" ] && ok "two overlapping holes cut into one body ($t)" || fail "the holes: '$t'"
    python3 -c 'import sys; c = dict((x.split(":")[0], x.split(":")[1:]) for x in sys.argv[1].split()); m = dict((x.split(":")[0], x.split(":")[1:]) for x in sys.argv[2].split())
ty, tz = map(float, m["holeA"][0].split(",")); sys.exit(not (list(m) == ["body", "holeA", "holeB"] and 0.15 < ty < 0.35 and abs(tz) < 0.05 and m["holeB"] == c["holeB"] and m["body"] == c["body"]))' "$(cutters holes_before.json)" "$(cutters holes_moved.json)" \
      && ok "a tap in hole A selects its cutter; the handle drags it up, hole B and the body stay ($(cutters holes_moved.json))" || fail "hole drag: $(cutters holes_before.json) -> $(cutters holes_moved.json)"
    python3 -c 'import sys; a = dict((x.split(":")[0], float(x.split(":")[2])) for x in sys.argv[1].split()); b = dict((x.split(":")[0], float(x.split(":")[2])) for x in sys.argv[2].split())
sys.exit(not (abs(b["holeA"] / a["holeA"] - 2) < 0.05 and b["holeB"] == a["holeB"]))' "$(cutters holes_moved.json)" "$(cutters holes_deeper.json)" \
      && ok "the cutter's length bar: twice as deep" || fail "hole length bar: $(cutters holes_moved.json) -> $(cutters holes_deeper.json)"
    for f in holes_moved holes_deeper; do
      "$blot" mesh "$f.json" -o "$f.ply" --check -q >"$f.mesh.log" 2>&1 && ok "$f.json: the mesh is closed (blot mesh --check)" || { fail "$f.json: blot mesh --check"; tail -3 "$f.mesh.log"; }
    done
  fi
  ;;
script)
  # A Python scene script in the modeler: `blot SCENE.py` evaluates it; with no scene file to
  # save back to, the scene is saved as JSON (--save, or the save action with a .json path),
  # and a save over the script (a path that is not .json) is refused with a located error.
  jug="$src/scenes/python/jug.py"; want=$(by_type "$jug")
  if replay pyopen "$jug" --save jug_saved.json; then
    t=$(by_type jug_saved.json); [ -n "$want" ] && [ "$t" = "$want" ] && ok "blot jug.py: the script's scene, saved as JSON ($t)" || fail "blot jug.py --save: '$t', wanted '$want'"
  fi
  cp "$jug" jug.py
  printf '{"format": "blot-session", "version": 1, "view": {"width": 1280, "height": 800}, "events": [\n  {"type": "ui", "action": "open", "path": "jug.py"},\n  {"type": "ui", "action": "save", "path": "jug.py"},\n  {"type": "ui", "action": "save", "path": "jug_session.json"}]}\n' >pysave.json
  if timeout 60 "$blot" --recovery-file "$tmp/ps.json" --replay pysave.json >ps.log 2>&1; then fail "saving over the script: exit 0"
  else grep -q "pysave.json:3:3: Save writes a scene file: give a .json path, not jug.py (jug.py is a Python script" ps.log && cmp -s jug.py "$jug" \
    && ok "a save over the script: a located error, the script unchanged" || fail "save over the script: $(head -2 ps.log)"
    [ "$(by_type jug_session.json)" = "$want" ] && ok "the open action takes a script; the save action writes its scene as JSON" || fail "open jug.py, save: $(by_type jug_session.json)"
  fi
  ;;
script_run)
  # Scripts run off the UI thread: a script past --timeout, and one cancelled by the session's
  # "cancel-script", leave the document as it was with the message at the script's line; a
  # cancel is not a failure, a time limit is; the start scene's failure writes nothing.
  printf 'import blot\nwhile True:\n    pass\n' >forever.py
  cp "$src/scenes/sphere.json" sphere.json
  printf '{"format": "blot-session", "version": 1, "view": {"width": 1280, "height": 800}, "events": [\n  {"type": "ui", "action": "open", "path": "sphere.json"},\n  {"type": "ui", "action": "save", "path": "before.json"},\n  {"type": "ui", "action": "open", "path": "forever.py"},\n  {"type": "ui", "action": "save", "path": "after_timeout.json"}]}\n' >to.json
  status=0; timeout 60 "$blot" --recovery-file "$tmp/to.rec.json" --resolution 64 --timeout 1 --replay to.json >to.log 2>&1 || status=$?
  if [ "$status" = 1 ]; then ok "a script past --timeout: exit status 1"; else fail "a script past --timeout: exit status $status"; tail -3 to.log; fi
  grep -qE '^blot: to\.json:4:3: forever\.py:[23]: the script was stopped: it ran past its time limit of 1 s$' to.log \
    && ok "the time limit: the session's place and the script's line" || { fail "the time limit's message"; head -3 to.log; }
  [ -s after_timeout.json ] && same_scene before.json after_timeout.json && ok "the time limit: the document is unchanged" || fail "the time limit changed the document"
  printf '{"format": "blot-session", "version": 1, "view": {"width": 1280, "height": 800}, "events": [\n  {"type": "ui", "action": "open", "path": "sphere.json"},\n  {"type": "ui", "action": "save", "path": "before_c.json"},\n  {"type": "ui", "action": "open", "path": "forever.py"},\n  {"type": "ui", "action": "cancel-script"},\n  {"type": "ui", "action": "save", "path": "after_cancel.json"}]}\n' >cancel.json
  t0=$(date +%s)
  status=0; timeout 60 "$blot" --recovery-file "$tmp/c.rec.json" --resolution 64 --replay cancel.json --record cancel_rec.json >cancel.log 2>&1 || status=$?
  t1=$(date +%s)
  if [ "$status" = 0 ] && [ $((t1 - t0)) -lt 30 ]; then ok "cancel-script: exit status 0 after $((t1 - t0)) s"; else fail "cancel-script: exit status $status after $((t1 - t0)) s"; tail -3 cancel.log; fi
  grep -qE '^blot: cancel\.json:4:3: forever\.py:[23]: the script was stopped: cancelled$' cancel.log \
    && ok "cancel-script: the cancel message at the script's line" || { fail "cancel-script's message"; head -3 cancel.log; }
  [ -s after_cancel.json ] && same_scene before_c.json after_cancel.json && ok "cancel-script: the document is unchanged" || fail "cancel-script changed the document"
  python3 -c 'import json,sys; a=[e.get("action") for e in json.load(open(sys.argv[1]))["events"]]; sys.exit(a != ["open", "save", "open", "cancel-script", "save"])' cancel_rec.json \
    && ok "cancel-script is recorded" || fail "the recording: $(head -c 300 cancel_rec.json)"
  # The command line's script: past its time limit nothing is written; cancelled, the
  # session goes on with the empty document.
  status=0; timeout 60 "$blot" --recovery-file "$tmp/s.rec.json" --resolution 64 forever.py --timeout 1 --save never.json >start.log 2>&1 || status=$?
  if [ "$status" = 1 ] && [ ! -e never.json ] && grep -qE '^blot: forever\.py:[23]: the script was stopped: it ran past its time limit of 1 s$' start.log; then
    ok "blot forever.py --timeout 1: stopped, exit status 1, nothing written"
  else fail "blot forever.py --timeout 1: status $status, $(head -2 start.log)"; fi
  printf '{"format": "blot-session", "version": 1, "view": {"width": 1280, "height": 800}, "events": [\n  {"type": "ui", "action": "cancel-script"}]}\n' >cancel_start.json
  if replay cstart forever.py --replay cancel_start.json --save cancelled_start.json; then
    grep -qE '^blot: forever\.py:[23]: the script was stopped: cancelled$' cstart.log && [ -z "$(by_type cancelled_start.json)" ] \
      && ok "the start script cancelled by the session: an empty document" || fail "cancelling the start script: $(head -3 cstart.log)"
  fi
  # A quick script after a cancelled one: the interpreter serves the next script.
  cp "$src/scenes/python/jug.py" jug.py
  printf '{"format": "blot-session", "version": 1, "view": {"width": 1280, "height": 800}, "events": [\n  {"type": "ui", "action": "open", "path": "forever.py"},\n  {"type": "ui", "action": "cancel-script"},\n  {"type": "ui", "action": "open", "path": "jug.py"},\n  {"type": "ui", "action": "save", "path": "jug_after.json"}]}\n' >again.json
  if replay again --replay again.json; then
    [ "$(by_type jug_after.json)" = "$(by_type jug.py)" ] && grep -q '^blot: ran the script jug.py: ' again.log \
      && ok "a script opened after a cancelled one runs" || fail "after a cancel: $(by_type jug_after.json)"
  fi
  ;;
draw)
  # Drawing on the surface (surface_tube.json): an open stroke across a body becomes a tube
  # through the surface points under it, blended onto the body.
  if replay tube --replay "$sessions/surface_tube.json" --save tube_final.json --screenshot tube.png; then
    t=$(by_type tube.json); [ "$t" = "blend=1 inflation=1 polyline=1" ] && ok "surface stroke: a tube blended onto the body" || fail "surface stroke: '$t'"
    python3 -c 'import json,sys
def walk(n):
    if n.get("type") == "polyline": return n
    for c in n.get("children", []):
        r = walk(c)
        if r: return r
p = walk(json.load(open(sys.argv[1]))["root"])["points"]
sys.exit(not (len(p) >= 20 and all(q[2] > 0.1 for q in p) and p[0][0] < -0.2 < 0.2 < p[-1][0]))' tube.json \
      && ok "surface stroke: the centre line lies on the front of the body, left to right" || fail "surface stroke: the centre line"
  fi
  # 3D strokes on a drawing board (patch_board.json): the board placed facing the view, one
  # stroke waits as a tube, a second across it makes a surface patch of both, a third on it
  # fits it again; undo gives back the two-stroke patch, redo the three.
  strokes() { python3 -c 'import json,sys
def walk(n):
    yield n
    for c in n.get("children", []): yield from walk(c)
print(" ".join("%s:%d" % (n["type"], len(n.get("strokes", []))) for n in walk(json.load(open(sys.argv[1]))["root"])))' "$1"; }
  if replay patch --replay "$sessions/patch_board.json"; then
    [ "$(strokes patch_two.json)" = "patch:2" ] && [ "$(strokes patch_three.json)" = "patch:3" ] \
      && [ "$(strokes patch_undone.json)" = "patch:2" ] && [ "$(strokes patch.json)" = "patch:3" ] \
      && ok "drawing board: two crossing strokes make a patch, a third fits it again, undo and redo" \
      || fail "drawing board: $(strokes patch_two.json) / $(strokes patch_three.json) / $(strokes patch_undone.json) / $(strokes patch.json)"
    "$blot" mesh patch.json -o patch.ply --check -q >pm.log 2>&1 && ok "the board's patch meshes closed" || { fail "board patch: blot mesh --check"; tail -3 pm.log; }
  fi
  # 3D strokes on the surface (surface_patch.json): the first open stroke across a body is a
  # tube at once; the second, across the tube, opens the menu, and crossing Surface patch
  # fits both into a patch blended onto the body.
  if replay surface_patch --replay "$sessions/surface_patch.json"; then
    [ "$(strokes surface_patch.json)" = "blend:0 inflation:0 patch:2" ] && ok "surface patch: the menu's target fits the two strokes on the body" \
      || fail "surface patch: $(strokes surface_patch.json)"
  fi
  # Symmetric strokes (symmetric_ears.json): with View > Symmetric strokes on, a head and an ear
  # blended on are each mirrored in x = 0: two ears, and the head as drawn.
  if replay symmetric --replay "$sessions/symmetric_ears.json"; then
    t=$(by_type symmetric.json); [ "$t" = "blend=1 inflation=2 mirror=2" ] && ok "symmetric strokes: each shape under a mirror node" || fail "symmetric strokes: '$t'"
    "$blot" mesh symmetric.json -o symmetric.ply --check -q >sy.log 2>&1 && ok "the symmetric model meshes closed" || { fail "symmetric: blot mesh --check"; tail -3 sy.log; }
  fi
  # The tube's taper bar (tube_taper.json): the surface tube selected, its taper bar dragged
  # 96 px (taper 0.3: the ends at 0.7 of the radius, the middle at the radius), then its
  # radius bar 83 px (twice the radius, the radii with it); two undos take both back.
  if replay taper --replay "$sessions/tube_taper.json"; then
    tube() { python3 -c 'import json,sys
def walk(n):
    if n.get("type") == "polyline": return n
    for c in n.get("children", []):
        r = walk(c)
        if r: return r
p = walk(json.load(open(sys.argv[1]))["root"]); rs = p.get("radii", []); R = p.get("radius", 1)
print("none" if not rs else "%d/%d ends=%.2f,%.2f max=%.2f R=%.4f" % (len(rs), len(p["points"]), rs[0] / R, rs[-1] / R, max(rs) / R, R))' "$1"; }
    a=$(tube tube_tapered.json); b=$(tube tube_thicker.json)
    python3 -c 'import sys; a = sys.argv[1].split(); n, m = a[0].split("/"); e0, e1 = map(float, a[1][5:].split(",")); mx = float(a[2][4:])
sys.exit(not (n == m and abs(e0 - 0.7) < 0.01 and abs(e1 - 0.7) < 0.01 and mx > 0.95))' "$a" \
      && ok "taper bar: the ends at 1 - taper = 0.7 of the radius, the middle full ($a)" || fail "taper bar: $a"
    python3 -c 'import sys; a = sys.argv[1].split(); b = sys.argv[2].split(); sys.exit(not (a[1:3] == b[1:3] and abs(float(b[3][2:]) / float(a[3][2:]) - 2) < 0.02))' "$a" "$b" \
      && ok "a tapered tube's radius bar scales its radii ($b)" || fail "radius bar on a tapered tube: $a -> $b"
    [ "$(tube tube_untapered.json)" = none ] && same_scene tube.json tube_untapered.json && ok "taper and radius bars: one undo step each" || fail "taper undo: $(tube tube_untapered.json)"
    "$blot" mesh tube_tapered.json -o tube_tapered.ply --check -q >tt.log 2>&1 && ok "the tapered tube meshes closed" || { fail "tapered tube: blot mesh --check"; tail -3 tt.log; }
  fi
  # The live pen-and-ink preview (ink_preview.json): a body, the preview on, an orbit; the
  # final frame is the drawing from the new view, black strokes on white paper.
  if replay ink --replay "$sessions/ink_preview.json" --screenshot ink.png; then
    python3 -c 'import sys; sys.path.insert(0, sys.argv[2]); from check_png import read_png
w, h, px = read_png(sys.argv[1])
white = all(min(px(x, y)) >= 250 for x, y in [(240, 40), (1090, 40), (240, 760), (1090, 760), (300, 420)])
dark = sum(1 for y in range(200, 640, 2) for x in range(400, 880, 2) if max(px(x, y)) < 100)
sys.exit(not (white and dark > 200))' ink.png "$src/tests/app" && ok "ink preview: black strokes on white after the orbit" || fail "ink preview: the screenshot is not an ink drawing"
  fi
  # The progressive exact render (exact_render.json): the same body, View > Exact render, an
  # orbit; the run ends once the full-size exact image from the new view is shown.
  if replay exact --replay "$sessions/exact_render.json" --screenshot exact.png; then
    grep -q "^blot: exact render 1280x800 shown" "$tmp/exact.log" && ok "exact render: the full-size image is shown" || fail "exact render: never shown ($(tail -2 "$tmp/exact.log"))"
    check_png exact.png 1280 800 $corners model:640,420 && ok "exact render: the model on the background" || fail "exact render: the screenshot"
  fi
  # An export with nothing to export: the error names the action in the session file.
  printf '{"format": "blot-session", "version": 1, "view": {"width": 1280, "height": 800}, "events": [\n  {"type": "ui", "action": "export-image", "path": "x.jpg"}]}\n' >badexp.json
  if timeout 60 "$blot" --recovery-file "$tmp/bx.json" --replay badexp.json >bx.log 2>&1; then fail "export with nothing to export: exit 0"
  else grep -q "badexp.json:2:3: there is no model to export yet" bx.log && ok "export of an empty scene: a located error" || { fail "export error: $(head -2 bx.log)"; }; fi
  ;;
record)
  # The modeler's recording of these sessions (taps, handle drags, bars, scribbles,
  # oversketches, exports as pointer events and UI actions) replays to the same scene.
  cp "$src/tests/app/blend_pair.json" .
  for r in select_move_scribble_export rotate_scale oversketch operator_type hole_select tube_taper; do
    replay "rec1_$r" --replay "$sessions/$r.json" --record "rec_$r.json" --save "rec1_$r.scene.json" &&
      replay "rec2_$r" --replay "rec_$r.json" --save "rec2_$r.scene.json" &&
      { same_scene "rec1_$r.scene.json" "rec2_$r.scene.json" && ok "$r: the recording replays to the same scene" || fail "$r: the recording replays differently"; }
  done
  ;;
recovery)
  # Autosave while the modeler runs; kill it (no clean exit); the next start recovers.
  rec="$tmp/recovery.json"
  "$blot" --replay "$strokes/inflate.json" --stay --autosave 0.3 --recovery-file "$rec" >run1.log 2>&1 &
  pid=$!
  for _ in $(seq 1 150); do
    if [ -f "$rec" ] && [ "$(by_type "$rec" 2>/dev/null)" = "inflation=2 union=1" ]; then break; fi
    sleep 0.1
  done
  kill -KILL "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
  [ "$(by_type "$rec" 2>/dev/null)" = "inflation=2 union=1" ] && ok "autosave wrote the work before the kill" \
    || { fail "no recovery file with the work"; tail -5 run1.log; }
  # Without --recover a batch run leaves the recovery file alone and says where it is.
  timeout 60 "$blot" --save plain.json --recovery-file "$rec" >run2.log 2>&1
  grep -q "did not exit cleanly" run2.log && [ -f "$rec" ] && ok "the recovery file is offered, not overwritten" \
    || { fail "the recovery file was not offered"; tail -3 run2.log; }
  if timeout 60 "$blot" --recover --save recovered.json --screenshot recovered.png --recovery-file "$rec" >run3.log 2>&1; then
    [ "$(by_type recovered.json)" = "inflation=2 union=1" ] && ok "--recover restores the work" || fail "--recover: $(by_type recovered.json)"
    [ ! -f "$rec" ] && ok "a clean exit after saving removes the recovery file" || fail "the recovery file is still there"
    check_png recovered.png 1280 800 $corners "model:$(stroke_centre "$strokes/inflate.json" 0)" && ok "recovered screenshot" || fail "recovered screenshot"
  else
    fail "--recover: exit status $?"; tail -5 run3.log
  fi
  # A --stay replay that finds an earlier session's file at its --recovery-file still
  # autosaves: the earlier work moves aside first (no prompt in batch mode).
  stale="$tmp/stale.json"; cp "$src/scenes/sphere.json" "$stale"
  start_bg stay --replay "$strokes/inflate.json" --stay --autosave 0.3 --recovery-file "$stale"
  wait_line stay "autosaved 3 nodes to $stale" || fail "--stay with a stale --recovery-file: no autosave"
  stop_bg stay KILL
  same_scene "$src/scenes/sphere.json" "$tmp/stale.kept-1.json" && grep -qF "kept as $tmp/stale.kept-1.json" stay.err \
    && ok "--stay: the earlier work at --recovery-file is kept aside, and said so" || { fail "--stay: the stale file was not kept aside"; cat stay.err; }
  [ "$(by_type "$stale" 2>/dev/null)" = "inflation=2 union=1" ] && ok "--stay: autosave goes on with an earlier session's file there" \
    || fail "--stay: the recovery file holds '$(by_type "$stale" 2>/dev/null)'"
  # The same in the state folder: the earlier file (the old shared name) stays as it was, the
  # replay autosaves to its own.
  mkdir -p "$tmp/st1/blot"; cp "$src/scenes/sphere.json" "$tmp/st1/blot/recovery.json"
  XDG_STATE_HOME="$tmp/st1" start_bg stay2 --replay "$strokes/inflate.json" --stay --autosave 0.3
  if wait_line stay2 "autosaved 3 nodes to (.*)"; then
    own="${BASH_REMATCH[1]}"
    [ "$own" != "$tmp/st1/blot/recovery.json" ] && [ "$(by_type "$own")" = "inflation=2 union=1" ] && same_scene "$src/scenes/sphere.json" "$tmp/st1/blot/recovery.json" \
      && ok "--stay in the state folder: its own file autosaved ($(basename "$own")), the earlier one untouched" || fail "--stay in the state folder: $own"
  else fail "--stay in the state folder with an earlier file: no autosave"; fi
  stop_bg stay2 KILL
  # A recovery file that cannot be read: kept aside under a new name, said where; autosave goes on.
  bad="$tmp/corrupt.json"; printf '{"format": ' >"$bad"
  start_bg corrupt --recover --replay "$strokes/inflate.json" --stay --autosave 0.3 --recovery-file "$bad"
  wait_line corrupt "autosaved 3 nodes to $bad" || fail "a corrupt recovery file: autosave stopped"
  stop_bg corrupt KILL
  [ "$(cat "$tmp/corrupt.corrupt-1.json" 2>/dev/null)" = '{"format": ' ] && grep -qF "cannot recover: $bad" corrupt.err && grep -qF "kept as $tmp/corrupt.corrupt-1.json" corrupt.err \
    && ok "a corrupt recovery file is kept aside as corrupt.corrupt-1.json, with its new path on stderr" || { fail "corrupt recovery file: not kept aside"; cat corrupt.err; }
  [ "$(by_type "$bad" 2>/dev/null)" = "inflation=2 union=1" ] && ok "after a corrupt recovery file autosave goes on" || fail "after the corrupt file: '$(by_type "$bad" 2>/dev/null)'"
  ;;
windows)
  # Two windows at once (XDG_STATE_HOME: one state folder): each owns its recovery file,
  # neither is an orphan while it runs; a killed window's file is, and --recover takes the
  # newest orphan.
  dir="$XDG_STATE_HOME/blot"
  "$blot" sketch "$strokes/blend.json" -o ref_blend.json -q; want_b=$(by_type ref_blend.json); want_a="inflation=2 union=1"
  nb=$("$blot" info ref_blend.json --json | python3 -c 'import json,sys; print(sum(json.load(sys.stdin)["by_type"].values()))')
  start_bg A --replay "$strokes/inflate.json" --stay --autosave 0.3
  start_bg B --replay "$strokes/blend.json" --stay --autosave 0.3
  wait_line A "autosaved 3 nodes to (.*)" && fa="${BASH_REMATCH[1]}" || fail "window A did not autosave"
  wait_line B "autosaved $nb nodes to (.*)" && fb="${BASH_REMATCH[1]}" || fail "window B did not autosave"
  [ "${fa:-}" != "${fb:-}" ] && [ "$(dirname "${fa:-x}")" = "$dir" ] && [ "$(by_type "$fa")" = "$want_a" ] && [ "$(by_type "$fb")" = "$want_b" ] \
    && ok "two windows autosave to two files ($(basename "$fa"), $(basename "$fb"))" || fail "two windows: '${fa:-}' '${fb:-}'"
  [ "$(tr -d '\n' <"$fa.lock" 2>/dev/null)" = "${bg_pid[A]}" ] && ok "the lock file names its window's pid" || fail "lock file: '$(cat "$fa.lock" 2>/dev/null)', pid ${bg_pid[A]}"
  timeout 60 "$blot" --save c.json >c.log 2>&1
  grep -q "did not exit cleanly" c.log && fail "a live window's file was offered: $(head -3 c.log)" || ok "live windows' files are not offered"
  stop_bg A KILL
  timeout 60 "$blot" --save d.json >d.log 2>&1
  grep -qF "$fa" d.log && ! grep -qF "$fb" d.log && ok "a killed window's file is offered, the live one's not" || { fail "after the kill"; cat d.log; }
  # B ends by SIGTERM with unsaved work: its file is kept; now both are orphans, B's newer.
  stop_bg B TERM
  [ "$bg_status" = 143 ] && grep -qF "unsaved work is kept in $fb" B.err && ok "SIGTERM: the window exits (143) and keeps its unsaved work" || { fail "SIGTERM: status $bg_status"; cat B.err; }
  touch -d "2020-01-01 00:00" "$fa"
  if timeout 60 "$blot" --recover --save e.json >e.log 2>&1; then
    [ "$(by_type e.json)" = "$want_b" ] && grep -qF "restored the newest of 2 recovery files, $fb" e.log && grep -qF "$fa" e.log \
      && ok "--recover restores the newest orphan and names the other" || { fail "--recover with two orphans: $(by_type e.json)"; cat e.log; }
    [ "$(cd "$dir" && ls *.json)" = "$(basename "$fa")" ] && ok "the restored file is gone, the other waits" || fail "after --recover: $(ls "$dir")"
  else fail "--recover with two orphans: exit status $?"; cat e.log; fi
  timeout 60 "$blot" --recover --save f.json >f.log 2>&1 && [ "$(by_type f.json)" = "$want_a" ] && [ -z "$(cd "$dir" && ls *.json 2>/dev/null)" ] \
    && ok "the next --recover restores the other" || { fail "second --recover: $(by_type f.json)"; cat f.log; }
  # An explicit --recovery-file is locked too: a second window on it is refused.
  start_bg C --replay "$strokes/inflate.json" --stay --autosave 0.3 --recovery-file "$tmp/shared.json"
  wait_line C "autosaved" || fail "window C did not autosave"
  timeout 60 "$blot" --replay "$strokes/blend.json" --stay --recovery-file "$tmp/shared.json" >g.log 2>&1
  st=$?; [ "$st" = 1 ] && grep -qF "$tmp/shared.json: this is the recovery file of a running blot (pid ${bg_pid[C]})" g.log \
    && ok "a --recovery-file in use by a running window is refused" || { fail "shared --recovery-file: status $st"; cat g.log; }
  stop_bg C KILL
  ;;
stream)
  # --record streams. SIGTERM and SIGINT write the recording and exit; after kill -9 the file
  # is complete up to its last write. Each recording replays to the scene the run saved.
  for sig in TERM INT; do
    start_bg "rec$sig" --replay "$strokes/blend.json" --stay --record "rec_$sig.json" --save "first_$sig.json"
    wait_line "rec$sig" "saved .*first_$sig.json" || fail "SIG$sig run: no save"
    stop_bg "rec$sig" "$sig"
    want=$((128 + $(kill -l "$sig")))
    [ "$bg_status" = "$want" ] && grep -q "recorded the session to rec_$sig.json" "rec$sig.out" && ok "SIG$sig: the recording is written, exit $want" \
      || { fail "SIG$sig: status $bg_status"; cat "rec$sig.err"; }
    replay "rr$sig" --replay "rec_$sig.json" --save "second_$sig.json" && { same_scene "first_$sig.json" "second_$sig.json" \
      && ok "SIG$sig: the recording replays to the same scene" || fail "SIG$sig: the recording replays differently"; }
  done
  start_bg kill9 --replay "$strokes/blend.json" --stay --record rec_kill.json --save first_kill.json
  if wait_line kill9 "recording: [0-9]+ events in rec_kill.json"; then
    cp rec_kill.json rec_mid.json
    python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); sys.exit(d["format"] != "blot-session" or not d["events"])' rec_mid.json \
      && ok "mid-session the recording on disk is a session ($(python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["events"]))' rec_mid.json) events)" || fail "mid-session recording"
    timeout 60 "$blot" --recovery-file "$tmp/mid.recovery.json" --resolution 64 --replay rec_mid.json >mid.log 2>&1; st=$?
    [ "$st" -le 1 ] && ! grep -q "events\[" mid.log && ok "the mid-session recording replays to its end (status $st)" || { fail "mid-session replay: status $st"; head -3 mid.log; }
  else fail "kill -9 run: the recording does not stream"; fi
  # Once the replay is done, the next streamed write holds every event; then kill -9.
  if wait_line kill9 "the replay is done; ([0-9]+) events recorded"; then
    n="${BASH_REMATCH[1]}"
    grep -q "recording: $n events" kill9.out || wait_line kill9 "recording: $n events" || fail "kill -9: no write of all $n events"
  else fail "kill -9 run: the replay did not end"; fi
  # The scene to compare with is saved after the replay ends: wait for it before the kill.
  grep -q "saved .*first_kill.json" kill9.out || wait_line kill9 "saved .*first_kill.json" || fail "kill -9 run: no save"
  stop_bg kill9 KILL
  replay rrkill --replay rec_kill.json --save second_kill.json && { same_scene first_kill.json second_kill.json \
    && ok "kill -9: the streamed recording replays to the same scene" || fail "kill -9: the recording replays differently"; }
  ;;
replay_ends)
  # Replays end. A session that ends inside a gesture ends it at the last position (a
  # warning); a press or an action while the pointer is down is an error at its place.
  st=0; timeout 60 "$blot" --recovery-file "$tmp/r1.json" --resolution 64 --replay "$sessions/gesture_unreleased.json" --save gu.json >gu.log 2>&1 || st=$?
  [ "$st" = 0 ] && grep -q "gesture_unreleased.json:2:3: the session ends inside the gesture pressed here" gu.log \
    && ok "a session ending inside a gesture: ended at the last position, with a located warning" || { fail "unreleased gesture: status $st"; tail -3 gu.log; }
  st=0; timeout 60 "$blot" --recovery-file "$tmp/r2.json" --resolution 64 --replay "$sessions/gesture_double_press.json" --save gd.json >gd.log 2>&1 || st=$?
  [ "$st" = 1 ] && [ ! -e gd.json ] && grep -q "^blot: .*gesture_double_press.json:3:3: events\[1\] is a press while the pointer is still down from events\[0\]" gd.log \
    && ok "press, press, release: a located error, nothing done" || { fail "double press: status $st"; tail -3 gd.log; }
  # A UI action while the pointer is down (a key pressed while dragging) is done at once,
  # inside the gesture; a stroke event there is an error at its place.
  st=0; timeout 60 "$blot" --recovery-file "$tmp/r3.json" --resolution 64 --replay "$sessions/gesture_ui_inside.json" --save gi.json >gi.log 2>&1 || st=$?
  eye=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["camera"]["eye"][2])' gi.json 2>/dev/null)
  [ "$st" = 0 ] && [ "$eye" = 3 ] && ok "a UI action inside a gesture: done inside it (zoomed to eye z $eye), the replay ends" || { fail "ui inside a gesture: status $st, eye z '$eye'"; tail -3 gi.log; }
  st=0; timeout 60 "$blot" --recovery-file "$tmp/r5.json" --resolution 64 --replay "$sessions/gesture_stroke_inside.json" >gs.log 2>&1 || st=$?
  [ "$st" = 1 ] && grep -q "gesture_stroke_inside.json:4:3: events\[2\] (a stroke) comes while the pointer is still down from events\[0\]" gs.log \
    && ok "a stroke event inside a gesture: a located error" || { fail "stroke inside a gesture: status $st"; tail -3 gs.log; }
  # Strokes over the tree panel and the navigation column and an open arc are errors at
  # their places (exit 1); the replay goes on to the good stroke.
  st=0; timeout 60 "$blot" --recovery-file "$tmp/r4.json" --resolution 64 --replay "$sessions/strokes_off_canvas.json" --save oc.json >oc.log 2>&1 || st=$?
  [ "$st" = 1 ] && grep -q "strokes_off_canvas.json:2:3: the stroke starts at (180, 400), over the tree panel, not on the canvas" oc.log \
    && ok "a stroke that starts over the tree panel: a located error" || { fail "stroke over the panel: status $st"; tail -4 oc.log; }
  grep -q "strokes_off_canvas.json:3:3: the stroke starts at (1260, 300), over the navigation column" oc.log \
    && ok "a stroke that starts over the navigation column: a located error" || fail "stroke over the navigation column: $(head -3 oc.log)"
  grep -q "strokes_off_canvas.json:4:3: .*open; a curve needs a closed contour" oc.log \
    && ok "an open stroke as an inflation: a located error" || fail "open stroke: $(head -3 oc.log)"
  [ "$(by_type oc.json 2>/dev/null)" = "inflation=1" ] && ok "the replay goes on: the good stroke is drawn" || fail "after the bad strokes: '$(by_type oc.json 2>/dev/null)'"
  ;;
relief)
  # The relief stroke files (scenes/relief) replayed in the app: boundaries and bumps chosen in
  # the menu's relief column, creases and the butterfly's refine (drawn from below, after its
  # stroke's camera) played onto the current relief; the saved scene is blot sketch's.
  for f in cat_mask butterfly gecko duck; do
    "$blot" sketch "$src/scenes/relief/$f.strokes.json" -o "ref_$f.json" -q || { fail "blot sketch $f"; continue; }
    replay "relief_$f" --replay "$src/scenes/relief/$f.strokes.json" --save "app_$f.json" || continue
    # The tree (the app saves its view as the camera: the butterfly's ends on the refine's).
    if python3 -c 'import json,sys; sys.exit(json.load(open(sys.argv[1]))["root"] != json.load(open(sys.argv[2]))["root"])' \
        "ref_$f.json" "app_$f.json"; then ok "replay of relief $f saves the tree blot sketch makes"
    else fail "replay of relief $f: the saved tree differs from blot sketch's"; fi
  done
  # Open strokes on a relief: the menu offers Tube, Crease, Refine and Relief; the session crosses
  # Tube for the first stroke and Crease for the second.
  if replay relief_open --replay "$sessions/relief_open_strokes.json" --save relief_open.json; then
    t=$(by_type relief_open.json); want="blend=1 polyline=1 relief=1"
    [ "$t" = "$want" ] && ok "relief: an open stroke crossed to Tube is a tube" || fail "relief open strokes: '$t', wanted '$want'"
    n=$(python3 -c 'import json,sys; r=json.load(open(sys.argv[1]))["root"]; r=[c for c in r["children"] if c["type"]=="relief"][0]; print(len(r.get("feature_lines", [])))' relief_open.json)
    [ "$n" = 1 ] && ok "relief: an open stroke crossed to Crease is a feature line" || fail "relief: $n feature lines, wanted 1"
  fi
  # A detail's bars and rows (relief_details.json): a hard bump's q bar, shown after its
  # stroke, dragged 240 px left turns the bump (q 2) into a dent (q -4); the band set from the
  # tree panel's detail row; the detail deleted, and one undo brings it back.
  if replay relief_details --replay "$sessions/relief_details.json"; then
    hb() { python3 -c 'import json,sys; r=json.load(open(sys.argv[1]))["root"]; print(" ".join("%g/%g" % (b["q"], b.get("band", 0.04)) for b in r.get("hard_bumps", [])) or "none")' "$1"; }
    got="$(hb rd_bump.json) $(hb rd_dent.json) $(hb rd_band.json) $(hb rd_deleted.json) $(hb rd_undone.json)"
    want="2/0.04 -4/0.04 -4/0.08 none -4/0.08"
    [ "$got" = "$want" ] && ok "relief details: the q bar makes a dent, the band is set, delete and undo" \
      || fail "relief details: '$got', wanted '$want'"
  fi
  # Sketch reuse (copy_paste.json): a relief with a hard bump copied and pasted over empty
  # space lands there with its bump, as a relief that takes a further detail stroke; two
  # undos take the detail and the paste back.
  if replay copy_paste --replay "$sessions/copy_paste.json"; then
    rel() { python3 -c 'import json,sys
def walk(n):
    yield n
    for c in n.get("children", []): yield from walk(c)
print(" ".join("%s:%d/%d" % (n.get("name"), len(n.get("hard_bumps", [])), len(n.get("soft_bumps", []))) for n in walk(json.load(open(sys.argv[1]))["root"]) if n["type"] == "relief"))' "$1"; }
    got="$(rel cp_pasted.json) | $(rel cp_detailed.json) | $(rel cp_undone.json)"
    want="tile:1/0 tile copy:1/0 | tile:1/0 tile copy:1/1 | tile:1/0"
    [ "$got" = "$want" ] && ok "copy and paste: the copy keeps its details and takes new ones; undo" || fail "copy and paste: '$got', wanted '$want'"
  fi
  ;;
headless)
  # No display: the mesh, a rendered image and a pen-and-ink drawing instead of a window.
  if out=$(env -u DISPLAY -u WAYLAND_DISPLAY timeout 60 "$blot" "$src/scenes/sphere.json" --headless-out out 2>&1); then
    grep -q "no display" <<<"$out" && ok "headless: says why" || fail "headless: no reason given: $out"
    for f in out/sphere.ply out/sphere.png out/sphere_ink.svg; do
      [ -s "$f" ] && grep -qF "$f" <<<"$out" && ok "headless: wrote and named $f" || fail "headless: $f"
    done
    grep -q "<svg" out/sphere_ink.svg && ok "headless: the drawing is SVG" || fail "headless: the drawing is not SVG"
  else
    fail "headless: exit status $?"; echo "$out" | head -5
  fi
  # A Python scene script is evaluated and written the same way.
  if out=$(env -u DISPLAY -u WAYLAND_DISPLAY timeout 60 "$blot" "$src/scenes/python/jug.py" --headless-out pyout 2>&1); then
    for f in pyout/jug.ply pyout/jug.png pyout/jug_ink.svg; do
      [ -s "$f" ] && grep -qF "$f" <<<"$out" && ok "headless jug.py: wrote and named $f" || fail "headless jug.py: $f"
    done
    head -c 3 pyout/jug.ply | grep -q ply && ok "headless jug.py: the mesh is PLY" || fail "headless jug.py: not a PLY mesh"
  else
    fail "headless jug.py: exit status $?"; echo "$out" | head -5
  fi
  # A scene with no surface writes nothing, not even the folder.
  printf '{"format": "blot-scene", "version": 1, "root": null}\n' >empty.json
  if env -u DISPLAY -u WAYLAND_DISPLAY "$blot" empty.json --headless-out emptyout >e.out 2>e.err; then
    fail "headless: an empty scene succeeded"
  else
    grep -q "no surface to mesh, render or draw, so nothing was written" e.err && [ ! -e emptyout ] \
      && ok "headless: an empty scene writes nothing and says why" || fail "headless empty scene: $(cat e.err); $(ls emptyout 2>&1)"
  fi
  env -u DISPLAY -u WAYLAND_DISPLAY "$blot" >nosc.out 2>nosc.err && fail "headless without a scene succeeded" \
    || { grep -q "give a scene" nosc.err && ok "headless without a scene: a clear message" || fail "headless without a scene: $(cat nosc.err)"; }
  env -u DISPLAY -u WAYLAND_DISPLAY "$blot" --replay "$strokes/inflate.json" >r.out 2>r.err && fail "headless --replay succeeded" \
    || { grep -q "need a window" r.err && ok "headless --replay: needs a window" || fail "headless --replay: $(cat r.err)"; }
  ;;
errors)
  # Bad inputs: a clear message with FILE:LINE:COL, a non-zero status, and nothing written.
  printf '{"format": "blot-session", "version": 1,\n "view": {"width": 800, "height": 600},\n "events": [{"type": "tap", "x": 1, "y": 2}]}\n' >bad1.json
  printf '{"format": "blot-session", "version": 1,\n "view": {"width": 800, "height": 600},\n "events": [{"type": "ui", "action": "undo", "speed": 2}]}\n' >bad2.json
  printf '{"format": "blot-session", "version": 1,\n "view": {"width": 800, "height": 600},\n "events": [{"type": "stroke", "stroke": {"action": "puff", "points": [[1, 2]]}}]}\n' >bad3.json
  printf '{"format": "blot-session", "version": 1, "view": {"width": 800, "height": 600}, "events": [\n  {"type": "move", "x": 1, "y": 2, "t": 5}, {"type": "move", "x": 1, "y": 2, "t": 4}]}\n' >bad4.json
  printf '{"format": "blot-session", "version": 1, "view": {"width": 800, "height": 600}, "events": [' >bad5.json
  chk() {
    local name="$1" pat="$2"; shift 2
    if "$blot" "$@" --save should-not-exist.json >err.out 2>err.log; then fail "$name: exit 0"; return; fi
    if [ -e should-not-exist.json ]; then fail "$name: wrote the output"; return; fi
    grep -qE -- "$pat" err.log && ok "$name" || { fail "$name: stderr does not match /$pat/"; head -3 err.log; }
  }
  chk "session: unknown event type" '^blot: bad1\.json:3:13: events\[0\]\.type must be' --replay bad1.json
  chk "session: unknown key in a UI action" '^blot: bad2\.json:3:55: unknown key "speed"' --replay bad2.json
  chk "session: a bad stroke object" '^blot: bad3\.json:3:42: events\[0\]\.stroke\.action must be one of' --replay bad3.json
  printf '{"format": "blot-session", "version": 1,\n "view": {"width": 800, "height": 600},\n "events": [{"type": "ui", "action": "set-type", "node": 1, "value": "point"}]}\n' >bad6.json
  chk "session: set-type to a primitive" '^blot: bad6\.json:3:70: events\[0\]\.value must be "blend", "union"' --replay bad6.json
  printf '{"format": "blot-session", "version": 1,\n "view": {"width": 800, "height": 600},\n "events": [{"type": "ui", "action": "set-detail", "node": 1, "list": "bumps", "index": 0, "key": "q", "value": 1}]}\n' >bad7.json
  chk "session: a detail list that is not one" '^blot: bad7\.json:3:71: events\[0\]\.list must be "soft_bumps"' --replay bad7.json
  printf '{"format": "blot-session", "version": 1,\n "view": {"width": 800, "height": 600},\n "events": [{"type": "ui", "action": "set-detail", "node": 1, "list": "soft_bumps", "index": 0, "key": "q", "value": 1}]}\n' >bad8.json
  chk "session: a key the detail does not have" '^blot: bad8\.json:3:104: events\[0\]\.key must be "f" for a soft_bumps entry' --replay bad8.json
  chk "session: time going back" '^blot: bad4\.json:2:83: events\[1\]\.t goes back in time' --replay bad4.json
  chk "session: truncated JSON" '^blot: bad5\.json:1:[0-9]+: ' --replay bad5.json
  chk "session: missing file" '^blot: (.*)no-such-session\.json' --replay no-such-session.json
  chk "modeler: missing scene" '^blot: (.*)no-such-scene\.json' no-such-scene.json
  printf 'import blot\nscene = blot.Scene(1/0)\n' >badscript.py
  chk "modeler: a scene script that fails" '^blot: badscript\.py:2: ZeroDivisionError' badscript.py
  chk "modeler: a scene given as session" 'format must be "blot-session" or "blot-strokes"' --replay "$src/scenes/sphere.json"
  chk "modeler: a bad screenshot name" 'must be a \.png' --replay "$strokes/inflate.json" --screenshot shot.jpg
  # An output that cannot be written, or one onto an input: an error at start, before any
  # window work (these runs have no display).
  chk0() {
    local name="$1" pat="$2"; shift 2
    if "$blot" "$@" >err.out 2>err.log; then fail "$name: exit 0"; return; fi
    grep -qE -- "$pat" err.log && ok "$name" || { fail "$name: stderr does not match /$pat/"; head -3 err.log; }
  }
  chk0 "--record into a missing folder" '^blot: no-such-dir/rec\.json: --record: the folder no-such-dir cannot be used' --replay "$strokes/inflate.json" --record no-such-dir/rec.json
  touch afile
  chk0 "--record under a file" '^blot: afile/rec\.json: --record: afile is not a folder' --record afile/rec.json
  if [ "$(id -u)" = 0 ]; then ro=/sys; else mkdir ro; chmod 555 ro; ro=ro; fi
  chk0 "--record into a read-only folder" "^blot: $ro/rec\\.json: --record: cannot write in the folder $ro" --record "$ro/rec.json"
  cp "$src/scenes/sphere.json" scene.json; cp scene.json scene.orig; ln -s scene.json link.json; ln scene.json hard.json
  for out in scene.json link.json hard.json; do
    for opt in --save --record; do
      chk0 "$opt $out onto the scene being opened" "^blot: $out: $opt would write over the scene being opened" scene.json "$opt" "$out"
    done
  done
  cmp -s scene.json scene.orig && ok "the scene is unchanged" || fail "the scene was written over"
  cp "$strokes/inflate.json" sess.json; ln -s sess.json sess_link.json
  chk0 "--record onto the session being replayed" '^blot: sess_link\.json: --record would write over the session being replayed \(sess\.json, the same file\)' --replay sess.json --record sess_link.json
  cmp -s sess.json "$strokes/inflate.json" && ok "the session is unchanged" || fail "the session was written over"
  chk0 "--record and --save onto one file" '^blot: out\.json: --save and --record name the same file' --replay sess.json --record out.json --save out.json
  chk0 "the modeler's --timeout is checked" '^blot: --timeout must be a non-negative number' scene.json --timeout -1
  if "$blot" --timeout 1 info "$src/scenes/sphere.json" >err.out 2>err.log; then fail "the modeler's --timeout before a command: exit 0"
  else grep -q -- '--timeout applies to the modeler' err.log && ok "the modeler's --timeout before a command is refused" || fail "--timeout before a command: $(head -2 err.log)"; fi
  if "$blot" --replay x.json info "$src/scenes/sphere.json" >err.out 2>err.log; then fail "modeler options with a subcommand: exit 0"
  else grep -q -- '--replay applies to the modeler' err.log && ok "modeler options with a subcommand" || fail "modeler options with a subcommand: $(head -2 err.log)"; fi
  ;;
*)
  echo "unknown case $case"; exit 2 ;;
esac

echo "$fails failures"
exit "$fails"
