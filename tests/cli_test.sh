#!/usr/bin/env bash
# End-to-end checks of the blot command line: exit codes, messages with locations, outputs.
# Usage: cli_test.sh BLOT_BINARY REPOSITORY_ROOT. The exit status is the number of failures.
set -u
blot="$1"; src="$2"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
source "$(dirname "$0")/test_lib.sh"

[ -x "$blot" ] || { echo "FAIL: $blot is not an executable"; exit 1; }
cd "$src" || { echo "FAIL: cannot cd to $src"; exit 1; }
sphere=scenes/sphere.json

# ---- info --------------------------------------------------------------------------------
check "info prints the node count" 0 '^scenes/sphere\.json: 1 nodes \(1 primitives' -- "$blot" info "$sphere"
check "info lists the types" 0 '^ +point +1$' -- "$blot" info "$sphere"
check "info prints bounds" 0 '^bounds: \[-2, -2, -2\] \.\. \[2, 2, 2\]' -- "$blot" info "$sphere"

if out=$("$blot" info "$sphere" --json) && json_ok <<<"$out"; then
  echo "ok   info --json parses"
  nodes=$(json_get 'd["nodes"]' <<<"$out")
  [ "$nodes" = 1 ] && echo "ok   info --json node count" || fail "info --json: nodes = $nodes, wanted 1"
  bt=$(json_get 'd["by_type"]["point"], d["depth"], d["bounds"]["max"]' <<<"$out")
  [ "$bt" = "1 1 [2, 2, 2]" ] && echo "ok   info --json types, depth, bounds" || fail "info --json: got $bt"
else
  fail "info --json does not print JSON"; echo "${out:-}" | head -5
fi

# Every bundled scene (the stroke files there excepted) loads and reports itself as JSON.
# (One python3 for all of them: it starts slowly.)
scenes=$(python3 -c '
import glob, json
for f in sorted(glob.glob("scenes/*.json")):
    if json.load(open(f)).get("format") == "blot-scene": print(f)')
n=0
for f in $scenes; do
  n=$((n+1))
  "$blot" info "$f" --json >"$tmp/info$n.json" 2>"$tmp/info$n.err" || { fail "info --json $f"; head -3 "$tmp/info$n.err"; }
done
bad=$(python3 -c '
import json, sys
for i, f in enumerate(sys.argv[2:], 1):
    try:
        d = json.load(open(sys.argv[1] + "/info%d.json" % i))
        assert d["nodes"] >= 1 and d["depth"] >= 1 and sum(d["by_type"].values()) == d["nodes"]
    except Exception as e:
        print(f, repr(e))' "$tmp" $scenes 2>&1)
if [ "$n" -ge 1 ] && [ -z "$bad" ]; then echo "ok   info --json for all $n bundled scenes"
else fail "info --json of the bundled scenes ($n): $bad"; fi

# ---- eval --------------------------------------------------------------------------------
gt_half() { awk -v v="$1" 'BEGIN { exit !(v > 0.5) }'; }
centre=$("$blot" eval "$sphere" 0 0 0 --json | json_get 'd["value"]')
if [ -n "$centre" ] && gt_half "$centre"; then echo "ok   eval at the centre is inside ($centre)"
else fail "eval at the centre: value '$centre', wanted > 0.5"; fi
far=$("$blot" eval "$sphere" 10 10 10 --json | json_get 'd["value"], d["inside"], d["gradient"]')
[ "$far" = "0 False [0, 0, 0]" ] && echo "ok   eval far away is 0" || fail "eval far away: '$far', wanted value 0"
check "eval prints the value" 0 '^value 1 \(inside\)$' -- "$blot" eval "$sphere" 0 0 0
check "eval far point in text" 0 '^value 0 \(outside\)$' -- "$blot" eval "$sphere" 10 10 10
check "eval --reference agrees" 0 '^value 1 \(inside\)$' -- "$blot" eval "$sphere" 0 0 0 --reference
# Negative coordinates are numbers, not options.
check "eval negative coordinates" 0 '^value 0 \(outside\)$' -- "$blot" eval "$sphere" -3 0 0
check "eval near the surface" 0 '^value 0\.8' -- "$blot" eval "$sphere" -0.5 0 0
# The surface of an isolated point of radius 2 is at 0.4542 * 2 (DESIGN.md).
v=$("$blot" eval "$sphere" 0.9084 0 0 --json | json_get 'd["value"]')
awk -v v="$v" 'BEGIN { exit !(v > 0.49 && v < 0.51) }' && echo "ok   eval on the surface ($v)" \
  || fail "eval on the surface: value '$v', wanted 0.5"

# ---- errors ------------------------------------------------------------------------------
loc='^blot: .*:[0-9]+:[0-9]+: '
printf '{"format": "blot-scene", "version": 1,\n "root": {"type": "point", "radius": }}\n' >"$tmp/malformed.json"
check_stderr "malformed scene: located message" "$loc" -- "$blot" info "$tmp/malformed.json"
check_stderr "malformed scene: exact location" '^blot: .*/malformed\.json:2:38: expected a value' -- "$blot" info "$tmp/malformed.json"
check_stderr "malformed scene with eval" "$loc" -- "$blot" eval "$tmp/malformed.json" 0 0 0
printf '{"format": "blot-scene", "version": 1,\n "root": {"type": "point", "radius": -1}}\n' >"$tmp/negative.json"
check_stderr "negative radius: located message" "${loc}.*radius" -- "$blot" info "$tmp/negative.json"
printf '{"format": "blot-scene", "version": 1,\n "root": {"type": "sphere"}}\n' >"$tmp/unknown.json"
check_stderr "unknown node type" "${loc}unknown node type \"sphere\"" -- "$blot" info "$tmp/unknown.json"
printf '{"format": "blot-scene", "version": 1, "root": {"type": "point"' >"$tmp/truncated.json"
check_stderr "truncated scene" "${loc}unexpected end of file" -- "$blot" info "$tmp/truncated.json"
printf 'not json at all\n' >"$tmp/text.json"
check_stderr "not JSON" "^blot: .*text\.json:1:1: " -- "$blot" info "$tmp/text.json"

check_stderr "missing file: names the file" '^blot: .*does-not-exist\.json' -- "$blot" info "$tmp/does-not-exist.json"
check_stderr "missing file with eval" 'does-not-exist\.json' -- "$blot" eval "$tmp/does-not-exist.json" 0 0 0
check_stderr "a directory" '^blot: .*is a directory' -- "$blot" info "$tmp"
check_stderr "an empty stream" '^blot: /dev/null' -- "$blot" info /dev/null
# A scene read through a pipe (process substitution).
check "scene through a pipe" 0 ' 1 nodes ' -- "$blot" info <(cat "$sphere")

check "bad subcommand" nz '.' -- "$blot" frobnicate "$sphere"
check "no subcommand" nz '.' -- "$blot"
check "info without a scene" nz '.' -- "$blot" info
check "eval without coordinates" nz '.' -- "$blot" eval "$sphere"
check "eval with two coordinates" nz '.' -- "$blot" eval "$sphere" 0 0
check "eval with a word for a coordinate" nz '.' -- "$blot" eval "$sphere" 0 x 0
check "eval with a half number" nz '.' -- "$blot" eval "$sphere" 1.5abc 0 0
check "eval with nan" nz '.' -- "$blot" eval "$sphere" nan 0 0
check "unknown option" nz '.' -- "$blot" info "$sphere" --frobnicate
check "--version" 0 '^blot [0-9]+\.[0-9]+' -- "$blot" --version

# blot mesh: a file in each format, a topology check, and the errors (nothing written on failure).
jug="$src/scenes/jug.json"
for ext in obj ply stl glb; do
  check "mesh to .$ext" 0 "triangles" -- "$blot" mesh "$jug" -o "$tmp/jug.$ext" --resolution 32
  [ -s "$tmp/jug.$ext" ] || { echo "FAIL mesh to .$ext: no file"; fails=$((fails+1)); }
done
check "mesh --check: a closed manifold of genus 1 (the handle)" 0 "genus 1, 0 boundary edges, 0 non-manifold" -- \
  "$blot" mesh "$jug" -o "$tmp/check.ply" --resolution 48 --check
check "mesh --cache: through field caches, still closed" 0 "genus 1, 0 boundary edges, 0 non-manifold" -- \
  "$blot" mesh "$jug" -o "$tmp/cached.ply" --resolution 48 --cache --check
check "mesh --cell" 0 "cell 0.1," -- "$blot" mesh "$sphere" -o "$tmp/cell.stl" --cell 0.1
check "mesh -q prints nothing" 0 '^$' -- "$blot" mesh "$sphere" -o "$tmp/quiet.stl" -q
check_stderr "mesh: unknown extension" 'unknown mesh file extension' -- "$blot" mesh "$jug" -o "$tmp/jug.xyz"
check_stderr "mesh: resolution out of range" 'resolution must be between' -- "$blot" mesh "$jug" -o "$tmp/r.obj" --resolution 1
check_stderr "mesh: a cell size far too small" 'cells along the scene.s longest side \([0-9.]+\); it must give 2 to 4096' -- "$blot" mesh "$jug" -o "$tmp/tiny.obj" --cell 1e-9
check_stderr "mesh: missing folder" '^blot: ' -- "$blot" mesh "$jug" -o "$tmp/no/such/dir/x.obj"
check_stderr "mesh: bad scene" "$loc" -- "$blot" mesh "$tmp/malformed.json" -o "$tmp/bad.obj"
for f in jug.xyz r.obj bad.obj; do
  [ ! -e "$tmp/$f" ] || { echo "FAIL mesh wrote $f after an error"; fails=$((fails+1)); }
done

# blot vdb: a narrow-band level set; errors write nothing.
check "vdb writes a level set" 0 '/s\.vdb: [0-9]+ active voxels in [0-9]+ leaves, voxel size 0\.125, resolution 32, ' -- "$blot" vdb "$sphere" -o "$tmp/s.vdb" --resolution 32
check_stderr "vdb rejects a bad resolution" '^blot: --resolution must be between 8 and 2048' -- "$blot" vdb "$sphere" -o "$tmp/r.vdb" --resolution 4
check_stderr "vdb rejects other extensions" '^blot: .*/x\.obj: the output of blot vdb must be a \.vdb file$' -- "$blot" vdb "$sphere" -o "$tmp/x.obj"
if [ -s "$tmp/s.vdb" ] && [ ! -e "$tmp/r.vdb" ] && [ ! -e "$tmp/x.obj" ]; then echo "ok   vdb writes only successful outputs"; else echo "FAIL vdb outputs"; fails=$((fails+1)); fi
check "vdb -q prints nothing" 0 '^$' -- "$blot" vdb "$sphere" -o "$tmp/q.vdb" --resolution 16 -q
check "vdb of a scene script at a frame" 0 '/p\.vdb: [0-9]+ active voxels' -- "$blot" vdb scenes/python/steam_train.py --frame 2 -o "$tmp/p.vdb" --resolution 16
check "vdb --help lists its options" 0 '--resolution' -- "$blot" vdb --help

# Only blot-vdb, beside blot, links OpenVDB: blot runs it for `blot vdb`, and its other
# commands never load libopenvdb (its loading is most of a process's start-up).
if ldd "$blot" | grep -q openvdb; then fail "blot links libopenvdb"; else echo "ok   blot does not link libopenvdb"; fi
loaded=$(LD_DEBUG=files "$blot" --version 2>&1; LD_DEBUG=files "$blot" mesh "$sphere" -o "$tmp/nv.ply" --resolution 16 -q 2>&1)
if grep -q 'libopenvdb' <<<"$loaded"; then fail "blot --version or blot mesh loads libopenvdb"; else echo "ok   blot --version and blot mesh load no libopenvdb"; fi
[ -x "$(dirname "$blot")/blot-vdb" ] && echo "ok   blot-vdb is beside blot" || fail "no blot-vdb beside $blot"
mkdir -p "$tmp/lonely" && cp "$blot" "$tmp/lonely/blot"
check_stderr "vdb without its helper names it" '^blot: blot vdb needs blot-vdb, .*lonely/blot-vdb: No such file' -- \
  "$tmp/lonely/blot" vdb "$sphere" -o "$tmp/lonely.vdb" --resolution 16
[ ! -e "$tmp/lonely.vdb" ] && echo "ok   vdb without its helper writes nothing" || fail "vdb without its helper wrote a file"

# An empty scene ("root": null) is a valid document with no surface.
printf '{"format": "blot-scene", "version": 1, "root": null}\n' >"$tmp/empty.json"
check "info on an empty scene" 0 'bounds: empty' -- "$blot" info "$tmp/empty.json"
check "info --json on an empty scene" 0 '"bounds": null' -- "$blot" info "$tmp/empty.json" --json
check "eval on an empty scene" 0 '^value 0 ' -- "$blot" eval "$tmp/empty.json" 0 0 0
check_stderr "mesh of an empty scene is refused" 'empty\.obj: not written: the mesh has 0 triangles' -- "$blot" mesh "$tmp/empty.json" -o "$tmp/empty.obj"
[ ! -e "$tmp/empty.obj" ] && echo "ok   an empty mesh writes no file" || fail "an empty mesh wrote a file"
check "mesh --allow-empty of an empty scene" 0 ' 0 triangles' -- "$blot" mesh "$tmp/empty.json" -o "$tmp/empty.obj" --allow-empty


# ---- sketch ------------------------------------------------------------------------------
# Every bundled stroke file replays into a scene that loads and meshes as a closed manifold;
# "EXPECTED" is the topology of the bundled drawing (components, Euler characteristic, genus).
sketch_topology() {
  case "$1" in
    inflate) echo "2 components, Euler characteristic 4, genus 0" ;;   # a ball and a peanut
    inflate_hole) echo "1 components, Euler characteristic 0, genus 1" ;;  # a contour hole
    sweep) echo "2 components, Euler characteristic 4, genus 0" ;;
    revolve) echo "2 components, Euler characteristic 2, genus 1" ;;   # a torus and a top
    blend|dog|centipede|fish_fin|brushes) echo "1 components, Euler characteristic 2, genus 0" ;;
    cut) echo "1 components, Euler characteristic 0, genus 1" ;;       # a hole through a block
    *) echo "no expected topology for $1: add it to sketch_topology" ;;
  esac
}
# The resolution to check them at: the centipede's legs are thinner than a cell at 64.
sketch_resolution() { case "$1" in centipede) echo 256 ;; *) echo 64 ;; esac; }
nstrokes=0
for f in scenes/strokes/*.json; do
  b=$(basename "$f" .json); nstrokes=$((nstrokes+1))
  check "sketch $b" 0 "^$tmp/sk_$b\.json: [0-9]+ strokes, [0-9]+ nodes, " -- "$blot" sketch "$f" -o "$tmp/sk_$b.json"
  check "sketch $b: the scene loads" 0 "^$tmp/sk_$b\.json: [0-9]+ nodes \([0-9]+ primitives" -- "$blot" info "$tmp/sk_$b.json"
  check "sketch $b: a closed manifold" 0 "$(sketch_topology "$b"), 0 boundary edges, 0 non-manifold edges, 0 misoriented" -- \
    "$blot" mesh "$tmp/sk_$b.json" -o "$tmp/sk_$b.ply" --resolution "$(sketch_resolution "$b")" --check
done
[ "$nstrokes" -ge 7 ] && echo "ok   sketch: $nstrokes bundled stroke files" || fail "sketch: only $nstrokes bundled stroke files"
# The revolve torus on its own: one component of genus 1.
python3 -c '
import json, sys
d = json.load(open("scenes/strokes/revolve.json"))
d["strokes"] = [s for s in d["strokes"] if s.get("name") == "torus"]
assert len(d["strokes"]) == 1
json.dump(d, open(sys.argv[1], "w"))' "$tmp/torus_strokes.json"
check "sketch: a revolved circle beside its axis" 0 ' 1 strokes, 1 nodes' -- "$blot" sketch "$tmp/torus_strokes.json" -o "$tmp/torus.json"
check "sketch: the revolved circle is a torus" 0 "1 components, Euler characteristic 0, genus 1, 0 boundary edges, 0 non-manifold edges" -- \
  "$blot" mesh "$tmp/torus.json" -o "$tmp/torus.ply" --resolution 64 --check
check "sketch: the revolution node" 0 '^ +revolution +1$' -- "$blot" info "$tmp/torus.json"
# The scene takes the stroke file's view camera and the --grid of every new primitive.
check "sketch --grid 64" 0 ' 3 strokes, ' -- "$blot" sketch scenes/strokes/blend.json -o "$tmp/grid64.json" --grid 64
grids=$(json_get 'sorted({n.get("grid") for n in [d["root"]] + d["root"].get("children", [])} - {None}), d["camera"]["fov"]' <"$tmp/grid64.json")
[ "$grids" = "[64] 35" ] && echo "ok   sketch: --grid reaches the nodes, the camera is the view's" || fail "sketch --grid: got '$grids'"
check "sketch -q prints nothing" 0 '^$' -- "$blot" sketch scenes/strokes/inflate.json -o "$tmp/quiet.json" -q
[ -s "$tmp/quiet.json" ] && echo "ok   sketch -q still writes" || fail "sketch -q wrote nothing"

# The relief examples (scenes/relief, seed 000): each stroke file replays into one relief node
# equal to the bundled scene's (camera aside), which meshes closed: the leaf and the butterfly
# a thin shell of genus 0, the cat mask with its two eye holes genus 2.
for b in leaf butterfly cat_mask; do
  check "sketch relief $b" 0 "^$tmp/rl_$b\.json: [0-9]+ strokes, 1 nodes, " -- "$blot" sketch "scenes/relief/$b.strokes.json" -o "$tmp/rl_$b.json"
  same=$(python3 -c 'import json,sys; a=json.load(open(sys.argv[1])); b=json.load(open(sys.argv[2])); print(a["root"] == b["root"])' "$tmp/rl_$b.json" "scenes/relief/$b.json")
  [ "$same" = True ] && echo "ok   relief $b: the bundled scene is the stroke file's" || fail "relief $b: scenes/relief/$b.json differs from its stroke file's scene (regenerate it)"
  case "$b" in cat_mask) want="1 components, Euler characteristic -2, genus 2" ;; *) want="1 components, Euler characteristic 2, genus 0" ;; esac
  check "relief $b: a closed manifold" 0 "$want, 0 boundary edges, 0 non-manifold edges, 0 misoriented" -- \
    "$blot" mesh "scenes/relief/$b.json" -o "$tmp/rl_$b.ply" --resolution 160 --check
done
check "relief: info counts the node" 0 '^ +relief +1$' -- "$blot" info scenes/relief/leaf.json
check "relief: ink drawing" 0 '^$' -- "$blot" ink scenes/relief/cat_mask.json -o "$tmp/cat.svg" --particles 2000 -q
[ -s "$tmp/cat.svg" ] && echo "ok   relief: the cat mask drawn in ink" || fail "relief: no ink drawing"

# Errors: located, non-zero, and the output file is left as it was.
sk_header='{"format": "blot-strokes", "version": 1, "view": {"width": 1280, "height": 800},'
sentinel="sentinel: not a scene"
sk_fails() {  # sk_fails NAME PATTERN -- blot sketch arguments...: fails with PATTERN, output untouched
  local name="$1" pat="$2"; shift 3
  printf '%s\n' "$sentinel" >"$tmp/sk_out.json"
  check_stderr "$name" "$pat" -- "$blot" sketch "$@" -o "$tmp/sk_out.json"
  [ "$(cat "$tmp/sk_out.json")" = "$sentinel" ] || fail "$name: the existing output was changed"
  [ -z "$(ls -A "$tmp" | grep -F 'sk_out.json.')" ] || fail "$name: left a temporary file: $(ls -A "$tmp" | grep -F 'sk_out.json.')"
}
printf '%s\n "strokes": [\n  {"action": "puff", "points": [[1, 2], [3, 4]]}]}\n' "$sk_header" >"$tmp/bad_action.json"
sk_fails "sketch: unknown action, located" '^blot: .*/bad_action\.json:3:14: stroke 0\.action must be one of "inflate", ' -- "$tmp/bad_action.json"
printf '{"format": "blot-strokes", "version": 3, "view": {"width": 1280, "height": 800}, "strokes": []}\n' >"$tmp/bad_version.json"
sk_fails "sketch: unsupported version" "${loc}version 3 is not supported" -- "$tmp/bad_version.json"
printf '%s\n "strokes": [\n  {"action": "inflate", "points": [[1, 2], [3, 4]], "colour": [1, 0, 0]}]}\n' "$sk_header" >"$tmp/bad_key.json"
sk_fails "sketch: unknown key" "${loc}unknown key \"colour\" in stroke 0 \(known keys: .*color" -- "$tmp/bad_key.json"
printf '%s\n "strokes": [\n  {"action": "soft-bump", "points": [[100, 100], [200, 100], [200, 200], [100, 200], [100, 101]]}]}\n' "$sk_header" >"$tmp/bump_first.json"
sk_fails "sketch: a bump before any relief" "${loc}stroke 0 \(soft-bump\): .*draw a relief-boundary first" -- "$tmp/bump_first.json"
printf '%s\n "strokes": [\n  {"action": "relief-boundary", "points": [[1, 2], [3, 4]], "q": 2}]}\n' "$sk_header" >"$tmp/wrong_key.json"
sk_fails "sketch: a relief key on the wrong action" "${loc}stroke 0\.q applies to the \"hard-bump\" action only" -- "$tmp/wrong_key.json"
printf '%s\n "strokes": [\n  {"action": "feature-line", "points": [[1, 2], [3, 4]], "gamma": 2}]}\n' "$sk_header" >"$tmp/bad_gamma.json"
sk_fails "sketch: gamma out of range" "${loc}stroke 0\.gamma must be in \(0, 1\]" -- "$tmp/bad_gamma.json"
printf '%s\n "strokes": [\n  {"action": "inflate", "points": [[1, 2], [3, 4]],\n' "$sk_header" >"$tmp/truncated_strokes.json"
sk_fails "sketch: truncated file" "${loc}" -- "$tmp/truncated_strokes.json"
sk_fails "sketch: a scene given as the stroke file" "^blot: scenes/sphere\.json:[0-9]+:[0-9]+: .*(stroke file|blot-strokes)" -- "$sphere"
sk_fails "sketch: a stroke file given as --base" "^blot: scenes/strokes/inflate\.json:[0-9]+:[0-9]+: .*stroke file" -- scenes/strokes/blend.json --base scenes/strokes/inflate.json
sk_fails "sketch: a missing stroke file" '^blot: .*no-such-strokes\.json' -- "$tmp/no-such-strokes.json"
sk_fails "sketch: a missing base scene" '^blot: .*no-such-scene\.json' -- scenes/strokes/blend.json --base "$tmp/no-such-scene.json"
sk_fails "sketch: --grid too small" '^blot: --grid must be between 16 and 1024' -- scenes/strokes/blend.json --grid 8
sk_fails "sketch: --grid too large" '^blot: --grid must be between 16 and 1024' -- scenes/strokes/blend.json --grid 1025
check "sketch: --grid that is not a number" nz '.' -- "$blot" sketch scenes/strokes/blend.json -o "$tmp/g.json" --grid many
check "sketch: no output" nz '.' -- "$blot" sketch scenes/strokes/blend.json
[ ! -e "$tmp/g.json" ] && echo "ok   sketch: a refused --grid writes nothing" || fail "sketch --grid many wrote its output"

# Degenerate strokes: the message names the stroke, at the stroke object's location.
python3 - "$tmp" <<'PY'
import json, math, sys
head = '{"format": "blot-strokes", "version": 1, "view": {"width": 1280, "height": 800},\n "strokes": [\n'
def loop(cx, cy, r, n=100, a1=2 * math.pi):
    m = n if a1 >= 2 * math.pi else n + 1
    return [[round(cx + r * math.cos(a1 * i / n), 2), round(cy + r * math.sin(a1 * i / n), 2), 8 * i] for i in range(m)]
def write(name, strokes):
    with open(sys.argv[1] + "/" + name, "w") as f:
        f.write(head + ",\n".join("  " + json.dumps(s) for s in strokes) + "\n]}\n")
write("deg_single.json", [{"action": "inflate", "points": [[640, 400, 0]]}])
write("deg_arc.json", [{"action": "inflate", "points": loop(640, 400, 150, 60, math.pi)}])
write("deg_blend.json", [{"action": "blend", "points": loop(640, 400, 100)}])
write("deg_cut.json", [{"action": "cut", "points": loop(640, 400, 100)}])
write("deg_second.json", [{"action": "inflate", "points": loop(640, 400, 100)},
                          {"action": "blend", "points": loop(100, 100, 30)}])
write("deg_contour.json", [{"action": "contour", "points": loop(640, 400, 100)}])
def eight(i, n=120):  # a figure eight with unequal lobes, starting away from the crossing
    a = 2 * math.pi * (i / n + 0.1)
    return [round(640 + 150 * math.sin(a) * (1.5 if math.sin(a) > 0 else 1), 2), round(400 + 60 * math.sin(2 * a), 2)]
write("deg_eight.json", [{"action": "sweep", "points": [eight(i) for i in range(120)]}])
write("base_blend.json", [{"action": "blend", "name": "bump", "points": loop(740, 400, 60)}])
PY
sk_fails "sketch: a single point" '^blot: .*/deg_single\.json:3:3: stroke 0 .*single sample' -- "$tmp/deg_single.json"
sk_fails "sketch: an open arc to inflate" '^blot: .*/deg_arc\.json:3:3: stroke 0 .*open' -- "$tmp/deg_arc.json"
sk_fails "sketch: a stroke that crosses itself" '^blot: .*/deg_eight\.json:3:3: stroke 0 .*crosses itself' -- "$tmp/deg_eight.json"
sk_fails "sketch: a blend over empty space" '^blot: .*/deg_blend\.json:3:3: stroke 0 \(blend\): .*over the model' -- "$tmp/deg_blend.json"
sk_fails "sketch: a cut over empty space" '^blot: .*/deg_cut\.json:3:3: stroke 0 \(cut\): .*over the model' -- "$tmp/deg_cut.json"
sk_fails "sketch: the second stroke fails" '^blot: .*/deg_second\.json:4:3: stroke 1 \(blend\): ' -- "$tmp/deg_second.json"
sk_fails "sketch: a contour with nothing before it" '^blot: .*/deg_contour\.json:3:3: stroke 0 \(contour\): .*previous' -- "$tmp/deg_contour.json"

# The complete example of docs/stroke-format.md replays as described there.
python3 -c '
import sys
text = open("docs/stroke-format.md").read()
start = text.index("```json", text.index("<!-- example:")) + len("```json")
open(sys.argv[1], "w").write(text[start:text.index("```", start)])' "$tmp/doc_example.json"
check "sketch: the documented example" 0 ' 3 strokes, 5 nodes, ' -- "$blot" sketch "$tmp/doc_example.json" -o "$tmp/doc_example_scene.json"
check "sketch: the documented example is a ball with a tunnel" 0 "1 components, Euler characteristic 0, genus 1, 0 boundary edges, 0 non-manifold" -- \
  "$blot" mesh "$tmp/doc_example_scene.json" -o "$tmp/doc_example.ply" --resolution 64 --check

# --base: sketching onto an existing scene. The blend stroke lies over the sphere of
# scenes/sphere.json, so it blends with it; without the base it has nothing to blend with.
check "sketch --base: a blend onto the sphere" 0 ' 1 strokes, 3 nodes' -- "$blot" sketch "$tmp/base_blend.json" --base "$sphere" -o "$tmp/based.json"
check "sketch --base: the blend node" 0 '^ +blend +1$' -- "$blot" info "$tmp/based.json"
check "sketch --base: the sphere is kept" 0 '^ +point +1$' -- "$blot" info "$tmp/based.json"
check "sketch --base: the stroke's inflation" 0 '^ +inflation +1$' -- "$blot" info "$tmp/based.json"
check "sketch --base: closed" 0 "1 components, Euler characteristic 2, genus 0, 0 boundary edges, 0 non-manifold" -- \
  "$blot" mesh "$tmp/based.json" -o "$tmp/based.ply" --resolution 64 --check
named=$(json_get '[c.get("name") for c in d["root"]["children"]] if d["root"]["type"] == "blend" else d["root"]["type"]' <"$tmp/based.json")
[ "$named" = "['ball', 'bump']" ] && echo "ok   sketch --base: the sphere and the bump under the blend" || fail "sketch --base: root children $named"
sk_fails "sketch: the same blend without a base" '^blot: .*/base_blend\.json:3:3: stroke 0 \(blend\): ' -- "$tmp/base_blend.json"

# ---- render ------------------------------------------------------------------------------
# png_size FILE: the PNG signature and IHDR size as "SIGNATURE WIDTHxHEIGHT" (from the bytes).
png_size() {
  local sig w h
  sig=$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')
  w=$(od -An -tu1 -j16 -N4 "$1" | awk '{ print $1 * 16777216 + $2 * 65536 + $3 * 256 + $4 }')
  h=$(od -An -tu1 -j20 -N4 "$1" | awk '{ print $1 * 16777216 + $2 * 65536 + $3 * 256 + $4 }')
  echo "$sig ${w}x$h"
}
check "render writes a PNG and a summary" 0 "^$tmp/jug\.png: 64x48, mesh, build [0-9.]+ s, render [0-9.]+ s \([0-9.]+ M rays, " -- \
  "$blot" render "$jug" -o "$tmp/jug.png" --width 64 --height 48
[ "$(png_size "$tmp/jug.png")" = "89504e470d0a1a0a 64x48" ] && echo "ok   render: a 64x48 PNG" || fail "render: $tmp/jug.png is '$(png_size "$tmp/jug.png")'"
check "render --exact" 0 "^$tmp/jug_exact\.png: 40x30, exact field, " -- \
  "$blot" render "$jug" -o "$tmp/jug_exact.png" --width 40 --height 30 --exact --ao 2 --supersample 2
[ "$(png_size "$tmp/jug_exact.png")" = "89504e470d0a1a0a 40x30" ] && echo "ok   render --exact: a 40x30 PNG" || fail "render --exact: '$(png_size "$tmp/jug_exact.png")'"
# Not a terminal: no progress bar on stderr; -q prints nothing at all.
"$blot" render "$sphere" -o "$tmp/quiet.png" --width 16 --height 12 -q >"$tmp/out" 2>"$tmp/err"
if [ $? -eq 0 ] && [ ! -s "$tmp/out" ] && [ ! -s "$tmp/err" ] && [ -s "$tmp/quiet.png" ]; then echo "ok   render -q prints nothing, writes the image"
else fail "render -q: stdout '$(head -c 200 "$tmp/out")' stderr '$(head -c 200 "$tmp/err")'"; fi
"$blot" render "$sphere" -o "$tmp/plain.png" --width 16 --height 12 --no-shadows --ao 0 >/dev/null 2>"$tmp/err"
[ $? -eq 0 ] && [ ! -s "$tmp/err" ] && echo "ok   render: nothing on stderr off a terminal" || fail "render wrote to stderr: $(head -c 200 "$tmp/err")"
check "render --transparent --passes writes RGBA and the passes" 0 "^$tmp/clear\.depth\.png: depth [0-9.]+\.\.[0-9.]+ \(camera space\) as 0\.\.65535$" -- \
  "$blot" render "$jug" -o "$tmp/clear.png" --width 32 --height 24 --transparent --passes depth,normal --background 1,1,1
[ "$(od -An -tx1 -j25 -N1 "$tmp/clear.png" | tr -d ' ')" = 06 ] && echo "ok   render --transparent: an RGBA PNG" || fail "render --transparent: not RGBA"
[ "$(od -An -tx1 -j24 -N2 "$tmp/clear.depth.png" | tr -d ' ')" = 1000 ] && echo "ok   render --passes: a 16-bit grey depth PNG" || fail "render --passes: the depth PNG is not 16-bit grey"
[ -s "$tmp/clear.normal.png" ] && echo "ok   render --passes: the normal PNG" || fail "render --passes: no normal PNG"
check_stderr "render: a bad --background" "^blot: --background must be R,G,B with each between 0 and 1 \(got '1,2'\)$" -- \
  "$blot" render "$jug" -o "$tmp/bg.png" --width 8 --height 8 --background 1,2
check_stderr "render: an unknown pass" "^blot: --passes takes depth and normal, separated by commas \(got 'albedo'\)$" -- \
  "$blot" render "$jug" -o "$tmp/bg.png" --width 8 --height 8 --passes depth,albedo
[ ! -e "$tmp/bg.png" ] && echo "ok   render: nothing written for bad compositing options" || fail "render wrote $tmp/bg.png"
check "render of an empty scene" 0 "^$tmp/empty\.png: 8x6, mesh, " -- "$blot" render "$tmp/empty.json" -o "$tmp/empty.png" --width 8 --height 6
# Errors: a message, a non-zero status, and the output left as it was (here a sentinel).
render_fails() {  # render_fails NAME PATTERN -- blot render arguments...
  local name="$1" pat="$2"; shift 3
  printf '%s\n' "$sentinel" >"$tmp/r_out.png"
  check_stderr "$name" "$pat" -- "$blot" render "$@" -o "$tmp/r_out.png"
  [ "$(cat "$tmp/r_out.png")" = "$sentinel" ] || fail "$name: the existing output was changed"
  [ -z "$(ls -A "$tmp" | grep -F 'r_out.png.')" ] || fail "$name: left a temporary file: $(ls -A "$tmp" | grep -F 'r_out.png.')"
}
check_stderr "render: a .jpg output is refused" '^blot: .*/jug\.jpg: the output of blot render must be a \.png file$' -- \
  "$blot" render "$jug" -o "$tmp/jug.jpg" --width 8 --height 8
[ ! -e "$tmp/jug.jpg" ] && echo "ok   render: nothing written for a .jpg" || fail "render wrote $tmp/jug.jpg"
check_stderr "render: a missing folder" '^blot: .*/no/such/dir/x\.png' -- "$blot" render "$sphere" -o "$tmp/no/such/dir/x.png" --width 8 --height 8
printf '{"format": "blot-scene", "version": 1,\n "root": {"type": "point"},\n "lights": [{"direction": [0, 1, 0]},\n            {"direction": [0, 0, 0]}]}\n' >"$tmp/bad_lights.json"
render_fails "render: a zero light direction, located" '^blot: .*/bad_lights\.json:4:27: lights\[1\]\.direction must be a non-zero vector' -- "$tmp/bad_lights.json"
printf '{"format": "blot-scene", "version": 1,\n "root": {"type": "point"},\n "lights": [{"direction": [0, 1, 0], "colour": [1, 0, 0]}]}\n' >"$tmp/bad_light_key.json"
render_fails "render: an unknown light key, located" '^blot: .*/bad_light_key\.json:3:48: unknown key "colour" in lights\[0\]' -- "$tmp/bad_light_key.json"
printf '{"format": "blot-scene", "version": 1,\n "root": {"type": "point"},\n "lights": {"direction": [0, 1, 0]}}\n' >"$tmp/light_object.json"
render_fails "render: lights not an array, located" '^blot: .*/light_object\.json:3:12: lights must be ' -- "$tmp/light_object.json"
render_fails "render: a malformed scene" "$loc" -- "$tmp/malformed.json"
render_fails "render: --width 0" '^blot: image size 0x600 is out of range' -- "$sphere" --width 0
render_fails "render: --height 20000" '^blot: image size 800x20000 is out of range' -- "$sphere" --height 20000
render_fails "render: --ao 300" '^blot: ambient-occlusion samples must be 0\.\.256' -- "$sphere" --ao 300
render_fails "render: --supersample 0" '^blot: supersampling must be 1\.\.8' -- "$sphere" --supersample 0
render_fails "render: --resolution 1" '^blot: --resolution must be between 2 and 4096' -- "$sphere" --resolution 1
render_fails "render: a missing scene" '^blot: .*no-such-scene\.json' -- "$tmp/no-such-scene.json"
check "render: no output option" nz '.' -- "$blot" render "$sphere"
check "render: --width that is not a number" nz '.' -- "$blot" render "$sphere" -o "$tmp/w.png" --width wide
[ ! -e "$tmp/w.png" ] && echo "ok   render: a refused --width writes nothing" || fail "render --width wide wrote its output"

# ---- blot strokes3d --------------------------------------------------------------------------
check "strokes3d: the flower in two groups" 0 '/flower\.json: 11 strokes in 2 groups, 14 nodes' -- "$blot" strokes3d scenes/strokes3d/flower.json -o "$tmp/flower.json"
check "strokes3d: the tubes mesh watertight" 0 'check: 2 components, .* 0 boundary edges, 0 non-manifold edges' -- "$blot" mesh "$tmp/flower.json" -o "$tmp/flower.ply" --resolution 96 --check
check "strokes3d: the boat's hull fits a patch" 0 'group 1: a patch of 10 strokes' -- "$blot" strokes3d scenes/strokes3d/boat.json -o "$tmp/boat.json" --fit patches
check "strokes3d: the boat's mast stays a tube" 0 'group 2: stays tubes: a single stroke stays a tube' -- "$blot" strokes3d scenes/strokes3d/boat.json -o "$tmp/boat.json" --fit patches
check "strokes3d: the boat's sail fits a patch" 0 'group 3: a patch of 6 strokes' -- "$blot" strokes3d scenes/strokes3d/boat.json -o "$tmp/boat.json" --fit patches
check "strokes3d: the patches mesh watertight" 0 'check: 2 components, .* 0 boundary edges, 0 non-manifold edges' -- "$blot" mesh "$tmp/boat.json" -o "$tmp/boat.ply" --resolution 128 --check
check "strokes3d: a stroke on a base scene's patch fits it again" 0 'group 1: a patch of 11 strokes' -- "$blot" strokes3d tests/data/boat_extra_stroke.json --fit patches --base "$tmp/boat.json" -o "$tmp/boat3.json"
check "strokes3d: --fit takes tubes or patches" 1 'fit must be tubes or patches, not "nurbs"' -- "$blot" strokes3d scenes/strokes3d/boat.json -o "$tmp/boat2.json" --fit nurbs
check "strokes3d: onto a base scene" 0 '/flower2\.json: 11 strokes in 2 groups, 15 nodes' -- "$blot" strokes3d scenes/strokes3d/flower.json -o "$tmp/flower2.json" --base "$sphere"
printf '{"format": "blot-strokes3d", "version": 1, "strokes": [{"points": [[0, 0, 0]]}]}\n' >"$tmp/bad3d.json"
check_stderr "strokes3d: a one-point stroke" '^blot: .*bad3d\.json:1:67: strokes\[0\]\.points needs at least 2 points' -- "$blot" strokes3d "$tmp/bad3d.json" -o "$tmp/never3d.json"
[ ! -e "$tmp/never3d.json" ] && echo "ok   strokes3d: nothing written on failure" || fail "strokes3d wrote its output on failure"

# ---- scene scripts (.py) ------------------------------------------------------------------
check "script: info on a Python scene" 0 '^scenes/python/jug\.py: 18 nodes \(14 primitives' -- "$blot" info scenes/python/jug.py
check "script: mesh a Python scene" 0 'triangles' -- "$blot" mesh scenes/python/twist.py -o "$tmp/twist_py.ply" --resolution 48 --check
check "script: the Murex shell meshes watertight" 0 '0 boundary edges, 0 non-manifold edges, 0 misoriented' -- "$blot" mesh scenes/python/murex.py -o "$tmp/murex.ply" --resolution 96 --check
f0=$("$blot" eval scenes/python/twist.py 1.65 1.5 0.2 --frame 0 2>&1); f3=$("$blot" eval scenes/python/twist.py 1.65 1.5 0.2 --frame 3 2>&1)
[ -n "$f0" ] && [ "$f0" != "$f3" ] && grep -q '^value' <<<"$f0" && echo "ok   script: --frame changes the twisted bar's field" || fail "script: --frame: '$f0' vs '$f3'"
printf 'import blot\n\ndef part(r):\n    return blot.point(radius=r)\n\nscene = part(-2)\n' >"$tmp/bad_script.py"
check_stderr "script: a bad node is reported at the script's line" '^blot: .*bad_script\.py:4: Error: point: radius = -2 is out of range' -- "$blot" info "$tmp/bad_script.py"
printf 'import blot\nscene = blot.point(\n' >"$tmp/syntax.py"
check_stderr "script: a syntax error with line and column" '^blot: .*syntax\.py:2:[0-9]+: SyntaxError: ' -- "$blot" mesh "$tmp/syntax.py" -o "$tmp/never.ply"
[ ! -e "$tmp/never.ply" ] && echo "ok   script: a failed script writes nothing" || fail "script: output written after a failed script"
check "script: ink from a script" 0 '/train\.svg: [0-9]+ strokes' -- "$blot" ink scenes/python/steam_train.py -o "$tmp/train.svg" --width 160 --height 120 --particles 500

# ---- blot ink --------------------------------------------------------------------------
check "ink: an SVG of the sphere's silhouette" 0 '^.*/ink\.svg: 1 strokes' -- "$blot" ink "$sphere" -o "$tmp/ink.svg" --width 200 --height 150 --no-hatching
grep -q '<polygon class="silhouette"' "$tmp/ink.svg" && grep -q 'viewBox="0 0 200 150"' "$tmp/ink.svg" \
  && echo "ok   ink: the SVG has a closed silhouette stroke and the page's viewBox" || fail "ink SVG content"
check "ink: a PNG" 0 '/ink\.png: ' -- "$blot" ink "$sphere" -o "$tmp/ink.png" --width 200 --height 150
[ "$(head -c 8 "$tmp/ink.png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] && echo "ok   ink: PNG signature" || fail "ink PNG signature"
check "ink: --timings" 0 '^timings: mesh .* ms, particles .* ms, silhouettes .* ms, creases .* ms, hatching .* ms, hidden lines \(mesh\) .* ms' -- "$blot" ink "$sphere" -o "$tmp/ink2.svg" --width 64 --height 48 --timings
check_stderr "ink: --particles out of range" '^blot: --particles must be 0 or between 100 and 100000' -- "$blot" ink "$sphere" -o "$tmp/p.svg" --particles 50
check "ink: hatching by default" 0 '/ink4\.svg: [0-9]{2,} strokes' -- "$blot" ink "$sphere" -o "$tmp/ink4.svg" --width 200 --height 150
grep -q 'class="hatch"' "$tmp/ink4.svg" && echo "ok   ink: hatch strokes in the SVG" || fail "ink: no hatch strokes"
check "ink: --stipple" 0 '/ink5\.svg: ' -- "$blot" ink "$sphere" -o "$tmp/ink5.svg" --width 200 --height 150 --stipple --no-hatching
grep -q 'class="stipple"' "$tmp/ink5.svg" && ! grep -q 'class="hatch"' "$tmp/ink5.svg" && echo "ok   ink: stipples without hatching" || fail "ink: --stipple --no-hatching"
check "ink: without particles" 0 '/ink3\.svg: 1 strokes' -- "$blot" ink "$sphere" -o "$tmp/ink3.svg" --width 64 --height 48 --particles 0
for m in field surfels; do
  check "ink: --hidden-lines $m" 0 "/ink_$m\\.svg: 1 strokes" -- "$blot" ink "$sphere" -o "$tmp/ink_$m.svg" --width 200 --height 150 --no-hatching --hidden-lines $m
done
check_stderr "ink: an unknown hidden-line method" '^blot: blot ink: unknown hidden-line method "zbuffer" \(expected "mesh", "field" or "surfels"\)' -- "$blot" ink "$sphere" -o "$tmp/p.svg" --hidden-lines zbuffer
check_stderr "ink: an unknown hatching direction" '^blot: blot ink: unknown hatching direction "up"' -- "$blot" ink "$sphere" -o "$tmp/p.svg" --hatch-direction up
check "ink: --width-by tone draws filled outlines" 0 '/ink6\.svg: ' -- "$blot" ink "$sphere" -o "$tmp/ink6.svg" --width 200 --height 150 --width-by tone --cross-hatch --hatch-measure curvature --hatch-direction min
grep -q '<path class="silhouette" fill="black"' "$tmp/ink6.svg" && echo "ok   ink: width-varying silhouette as a filled path" || fail "ink: --width-by tone"
# The scene's style sets the pen; the command line overrides it; a bad style is reported at its place.
python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); d["style"]={"hatching": False, "stroke_width": 3}; json.dump(d, open(sys.argv[2],"w"), indent=1)' "$sphere" "$tmp/styled.json"
check "ink: the scene's style" 0 '/ink7\.svg: 1 strokes' -- "$blot" ink "$tmp/styled.json" -o "$tmp/ink7.svg" --width 200 --height 150
grep -q 'stroke-width="3"' "$tmp/ink7.svg" && echo "ok   ink: style.stroke_width in the SVG" || fail "ink: style.stroke_width"
check "ink: the command line overrides the style" 0 '/ink8\.svg: 1 strokes' -- "$blot" ink "$tmp/styled.json" -o "$tmp/ink8.svg" --width 200 --height 150 --stroke-width 2
grep -q 'stroke-width="2"' "$tmp/ink8.svg" && echo "ok   ink: --stroke-width over style" || fail "ink: --stroke-width over style"
printf '{"format": "blot-scene", "version": 1,\n "root": {"type": "point", "id": 1, "center": [0,0,0], "radius": 1},\n "style": {"taper": 9}}\n' >"$tmp/badstyle.json"
check_stderr "ink: a bad style value" '^blot: .*badstyle\.json:3:21: style\.taper must be in \[0, 0\.5\]' -- "$blot" ink "$tmp/badstyle.json" -o "$tmp/p.svg"
echo sentinel >"$tmp/ink_keep.svg"
check_stderr "ink: a .pdf output is refused" '^blot: .*x\.pdf: the output of blot ink must be a \.svg or \.png file' -- "$blot" ink "$sphere" -o "$tmp/x.pdf"
check_stderr "ink: a tiny drawing is refused" '^blot: drawing size 4x48 is out of range' -- "$blot" ink "$sphere" -o "$tmp/ink_keep.svg" --width 4 --height 48
[ "$(cat "$tmp/ink_keep.svg")" = sentinel ] && echo "ok   ink: a failed drawing leaves the output untouched" || fail "ink overwrote its output on failure"

# ---- messages that name what was wrong ----------------------------------------------------
check_stderr "a mistyped command is named, with the one it resembles" "^blot: unknown command 'infoo' \(did you mean 'info'\?\)" -- "$blot" infoo "$sphere"
check_stderr "an unknown word is not opened as a scene" "^blot: unknown command 'frobnicate'" -- "$blot" frobnicate
check_stderr "CLI11's errors carry the blot: prefix" '^blot: .*(required|SCENE)' -- "$blot" mesh
check_stderr "info '' names the empty path" "^blot: cannot open '': the file name is empty" -- "$blot" info ""
check_stderr "info of a device says what it is" '^blot: /dev/null: cannot open: is a character device' -- "$blot" info /dev/null
check_stderr "ink --particles -1 is refused with the value typed" '\(got -1\)' -- "$blot" ink "$sphere" -o "$tmp/p.svg" --particles -1
check_stderr "ink --seed -1 is refused with the value typed" '^blot: --seed must be a non-negative integer \(got -1\)' -- "$blot" ink "$sphere" -o "$tmp/p.svg" --seed -1
check_stderr "mesh --cell 0 is refused" '^blot: --cell must be a positive cell size in world units \(got 0\)' -- "$blot" mesh "$sphere" -o "$tmp/c.ply" --cell 0
check_stderr "mesh --cell 1e9 is refused with the sizes that would do" 'cell size 1e\+09 gives .* cells along the scene.s longest side \(4\); it must give 2 to 4096, so a cell size between' -- "$blot" mesh "$sphere" -o "$tmp/c.ply" --cell 1e9
for cmd in mesh:ply render:png; do
  check_stderr "${cmd%:*} --resolution 1: the one resolution range" '^blot: --resolution must be between 2 and 4096 cells along the longest side \(got 1\)' -- "$blot" "${cmd%:*}" "$sphere" -o "$tmp/r.${cmd#*:}" --resolution 1
done
check "render accepts .PNG" 0 '' -- "$blot" render "$sphere" -o "$tmp/UP.PNG" --width 64 --height 48 --resolution 16 -q
check "ink accepts .SVG" 0 '' -- "$blot" ink "$sphere" -o "$tmp/UP.SVG" --width 64 --height 48 -q
printf '{"format": "blot-scene", "version": 1, "style": {"hatching": 7}, "root": {"type": "point"}}\n' >"$tmp/bad_style.json"
check_stderr "info checks the style as ink does" 'bad_style\.json:1:.*hatching' -- "$blot" info "$tmp/bad_style.json"
printf '{"format": "blot-scene", "version": 1, "lights": [{"direction": [0, 0, 0]}], "root": {"type": "point"}}\n' >"$tmp/bad_lights.json"
check_stderr "info checks the lights as render does" 'bad_lights\.json:1:' -- "$blot" info "$tmp/bad_lights.json"
printf '{"format": "blot-scene", "version": 1, "root": {"type": "point", "name": "a\xffb"}}\n' >"$tmp/bad_utf8.json"
check_stderr "invalid UTF-8 in a name is an error at its byte" 'bad_utf8\.json:1:[0-9]+: invalid UTF-8' -- "$blot" info "$tmp/bad_utf8.json"
printf '{"format": "blot-scene", "version": 1, "root": {"type": "point", "name": "a\\u0000b"}}\n' >"$tmp/nul.json"
check_stderr "a NUL in a name is an error" 'nul\.json:1:[0-9]+: .*NUL' -- "$blot" info "$tmp/nul.json"
printf '{"format": "blot-strokes3d", "version": 1, "strokes": []}\n' >"$tmp/no3d.json"
check_stderr "strokes3d with no strokes names the file" 'no3d\.json:1:[0-9]+: the 3D stroke file has no strokes' -- "$blot" strokes3d "$tmp/no3d.json" -o "$tmp/no3d_out.json"
printf '%s\n' '{"format": "blot-scene", "version": 1, "root": {"type": "sweep", "radius": 0.3, "length": 0.2,' \
  '"curve": [[[1e-9, 0], [0, 1e-9], [-1e-9, 0], [0, -1e-9]]]}}' >"$tmp/speck.json"
check_stderr "a radius far larger than its curve is refused, naming the cause" 'the radius 0\.3 is too large for a curve of size 2e-09' -- "$blot" info "$tmp/speck.json"
printf '%s\n' '{"format": "blot-scene", "version": 1, "root": {"type": "sweep", "curve": [[[0, 0], [0.5, 0.5], [1, 1]]]}}' >"$tmp/line.json"
check_stderr "a contour of collinear points says so" 'contour 0 encloses no area \(its points lie on a line\)' -- "$blot" info "$tmp/line.json"
printf 'import blot\nwhile True:\n    pass\n' >"$tmp/forever.py"
check_stderr "a script past --timeout is stopped at its line" 'forever\.py:[23]: the script was stopped: it ran past its time limit of 0\.5 s' -- "$blot" info "$tmp/forever.py" --timeout 0.5
check_stderr "--timeout must be a number of seconds" 'timeout must be a non-negative' -- "$blot" info "$tmp/forever.py" --timeout -1
doc_line=$(grep -m1 '^    scenes/gremlin.json: ' docs/cli.md | sed 's/^    //')
[ "$("$blot" info scenes/gremlin.json | head -1)" = "$doc_line" ] && echo "ok   docs/cli.md's gremlin summary matches blot info" \
  || fail "docs/cli.md says '$doc_line', blot info says '$("$blot" info scenes/gremlin.json | head -1)'"
# Out of memory (a 1.5 GB address-space limit): the message says what was being built and
# what to lower. Not under AddressSanitizer, whose shadow memory needs more address space.
if [ -z "${ASAN_OPTIONS:-}" ]; then
  echo old >"$tmp/huge.ply"
  check_stderr "out of memory names the work and what to lower" '^blot: out of memory while meshing scenes/sphere\.json at --resolution 4096; lower --resolution' -- \
    bash -c 'ulimit -v 1500000; exec "$0" "$@"' "$blot" mesh "$sphere" -o "$tmp/huge.ply" --resolution 4096 -q
  [ "$(cat "$tmp/huge.ply")" = old ] && echo "ok   out of memory leaves the old file" || fail "out of memory changed the output"
fi

echo "$fails failure(s)"
exit $fails
