#!/bin/sh
# Regenerates the fuzz seed corpora in tests/fuzz/corpus/ (docs/fuzzing.md):
# small `retex synth` bundles (JSON, PNG, PFM, .oni), hand-written meshes
# (no retex command writes one) and command lines, then, when the fuzz build
# exists (scripts/fuzz.sh builds build-fuzz/), minimises each corpus with
# libFuzzer's -merge=1 so only inputs that add coverage stay. Regression
# inputs (tests/fuzz/corpus/NAME/regress-*) and the seeds (seed-*) are always
# kept. EXTRA (e.g. the
# corpora of a long campaign, EXTRA/NAME/) is merged in too. Each corpus is
# kept under 200 KB by dropping its largest non-regression inputs.
# Usage: scripts/fuzz-corpus.sh [EXTRA]   (needs build/retex: the normal build)
set -eu
cd "$(dirname "$0")/.."
retex=build/retex
fuzz=build-fuzz/fuzz
corpus=tests/fuzz/corpus
[ -x "$retex" ] || { echo "fuzz-corpus: build $retex first" >&2; exit 1; }
extra=${1:-}
budget=204800
raw=$(mktemp -d /tmp/retex-fuzz-corpus.XXXXXX)
trap 'rm -rf "$raw"' EXIT INT TERM
for t in scene_json garment_json truth_json png pfm ply obj oni cli; do
	mkdir -p "$raw/$t"
done

# Bundles: every garment type, the smallest sizes synth writes.
for g in tshirt longsleeve pants; do
	d=$raw/synth-$g
	"$retex" synth --garment $g --seed 7 --size 64x64 --garment-size 128 --supersample 1 \
		-o "$d" >/dev/null
	cp "$d/scene/scene.json" "$raw/scene_json/$g.json"
	cp "$d/garment/garment.json" "$raw/garment_json/$g.json"
	cp "$d/truth/truth.json" "$raw/truth_json/$g.json"
	for f in "$d"/scene/*.png "$d"/garment/*.png; do
		cp "$f" "$raw/png/$g-$(basename "$(dirname "$f")")-$(basename "$f")"
	done
	cp "$d/truth/uv.pfm" "$raw/pfm/$g-uv.pfm"
done
"$retex" synth --garment tshirt --seed 3 --size 64x64 --oni "$raw/oni/synth-1.oni" --frames 1 \
	>/dev/null
# Small PFMs: one and three channels, both byte orders.
printf 'Pf\n2 1\n-1.0\n' >"$raw/pfm/gray-le.pfm"
head -c 8 /dev/zero >>"$raw/pfm/gray-le.pfm"
printf 'PF\n1 1\n1.0\n' >"$raw/pfm/rgb-be.pfm"
printf '\077\200\000\000\077\200\000\000\077\200\000\000' >>"$raw/pfm/rgb-be.pfm"

# Meshes: a quad and a tetrahedron, ASCII and binary PLY, OBJ.
cat >"$raw/ply/quad-ascii.ply" <<'PLY'
ply
format ascii 1.0
comment a unit quad as one polygon
element vertex 4
property float x
property float y
property float z
property uchar red
element face 1
property list uchar int vertex_indices
end_header
0 0 0 255
1 0 0 0
1 1 0.5 0
0 1 0 0
4 0 1 2 3
PLY
{
	printf 'ply\nformat binary_little_endian 1.0\nelement vertex 3\n'
	printf 'property float x\nproperty float y\nproperty double z\n'
	printf 'element face 1\nproperty list uchar uint vertex_index\nend_header\n'
	# (0,0,0) (1,0,0) (0,1,0): floats x, y, double z, little-endian
	printf '\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000'
	printf '\000\000\200\077\000\000\000\000\000\000\000\000\000\000\000\000'
	printf '\000\000\000\000\000\000\200\077\000\000\000\000\000\000\000\000'
	printf '\003\000\000\000\000\001\000\000\000\002\000\000\000'
} >"$raw/ply/tri-binary.ply"
cat >"$raw/obj/tetra.obj" <<'OBJ'
# a tetrahedron
o tetra
v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
vn 0 0 1
vt 0 0
f 1 3 2
f 1/1 2/1 4/1
f 1//1 4//1 3//1
f -3 -2 -1
OBJ
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n' >"$raw/obj/quad.obj"

# Command lines: one argument a line, each command with its options.
c=$raw/cli
printf -- '--help\n' >"$c/help"
printf -- '--version\n' >"$c/version"
printf 'run\n--scene\ns\n--garment\ng\n-o\nout\n--method\ngeodesic\n--device\ncpu\n--render\ncpu\n--lambda\n0.5\n--debug\n--segment\n' >"$c/run"
printf 'run\n--oni\nrec.oni\n--frames\n2-5\n--garment\ng\n-o\nout\n' >"$c/run-oni"
printf 'synth\n--garment\npants\n--seed\n4\n-o\nd\n--size\n64x64\n--garment-size\n128\n--supersample\n2\n--distance\n1.8\n--arm-angle\n20\n--person-height\n1.7\n--folds\n0.5\n--noise\n0\n--other-texture\n--oni\nf.oni\n--frames\n3\n' >"$c/synth"
printf 'capture\n--oni\nf.oni\n--frame\n0\n-o\nd\n--intrinsics\n365,365,256,212\n' >"$c/capture"
printf 'capture\n--device\nany\n--list\n' >"$c/capture-list"
printf 'segment\n--scene\ns\n-o\nout\n--points\n100\n--max-side\n64\n' >"$c/segment"
printf 'register\n--scene\ns\n--garment\ng\n-o\nout\n--points\n50\n--reg-points\n40\n--impl\nopencl\n' >"$c/register"
printf 'geodesic\n--mesh\nm.ply\n--source\n0\n--source\n3\n--impl\ncpu\n' >"$c/geodesic"
printf 'map\n--scene\ns\n--garment\ng\n-o\nm.pfm\n--method\neuclidean\n' >"$c/map"
printf 'render\n--scene\ns\n--garment\ng\n--mapping\nm.pfm\n-o\nr.png\n--render\ncpu\n' >"$c/render"
printf 'bench\ngeodesic\n--runs\n3\n--warmup\n1\n' >"$c/bench"
printf 'devices\n--json\n' >"$c/devices"
printf 'demo\n-o\nd\n--render\ncpu\n' >"$c/demo"

for t in scene_json garment_json truth_json png pfm ply obj oni cli; do
	mkdir -p "$corpus/$t"
	if [ -x "$fuzz/fuzz_$t" ]; then
		# Keep the regression inputs, replace the rest by the merge of the
		# old corpus and the new seeds.
		new=$raw/merged-$t
		mkdir -p "$new"
		more=
		[ -n "$extra" ] && [ -d "$extra/$t" ] && more=$extra/$t
		# shellcheck disable=SC2086
		"$fuzz/fuzz_$t" -merge=1 -close_fd_mask=3 "$new" "$corpus/$t" "$raw/$t" $more \
			>"$raw/merge-$t.log" 2>&1 ||
			{ cat "$raw/merge-$t.log" >&2; exit 1; }
		find "$corpus/$t" -type f ! -name 'regress-*' -delete
		cp "$new"/* "$corpus/$t/" 2>/dev/null || true
		# The seeds themselves stay, named seed-*: the well-formed inputs
		# every mutation starts from (the merge may keep a mutant instead).
		for f in "$raw/$t"/*; do
			cp "$f" "$corpus/$t/seed-$(basename "$f")"
		done
	else
		for f in "$raw/$t"/*; do
			cp "$f" "$corpus/$t/seed-$(basename "$f")"
		done
	fi
	# Over budget: drop the largest inputs that are not regression inputs.
	while [ "$(cat "$corpus/$t"/* | wc -c)" -gt $budget ]; do
		big=$(ls -S "$corpus/$t" | grep -v '^regress-\|^seed-' | head -1)
		[ -n "$big" ] || break
		rm -f "$corpus/$t/$big"
	done
	printf 'fuzz-corpus: %-13s %3d files, %s\n' "$t" "$(ls "$corpus/$t" | wc -l)" \
		"$(du -sh "$corpus/$t" | cut -f1)"
done
