#!/usr/bin/env bash
# The replay pages in a real browser (docs/replay.md, "Tested in a
# browser"): the pages of scenarios/panda-posture-600s.toml, of the Stewart
# Example 2 and of a hostile arm (link and joint names and a file name that
# are markup) are made by `zd track --html` and opened in headless Chromium
# by check.mjs. Prints each page's size and checks; exits 1 when one fails.
#   crates/zd-replay/browser-test/run.sh [ZD] [OUT_DIR]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../../.." && pwd)"
zd="${1:-$repo/target/debug/zd}"
out="${2:-$(mktemp -d)}"
mkdir -p "$out"
(cd "$here" && npm ci --no-audit --no-fund --ignore-scripts --loglevel=error)

"$zd" track "$repo/scenarios/panda-posture-600s.toml" --html "$out/panda-posture-600s.html" > /dev/null
"$zd" track "$repo/scenarios/stewart-example2.toml" --html "$out/stewart-example2.html" > /dev/null

# A hostile arm: the planar 5-link arm with markup for names.
hostile="$out/hostile"
mkdir -p "$hostile"
sed -e 's/"link2"/"\&lt;script\&gt;alert(1)\&lt;\/script\&gt;"/g' \
    -e 's/"joint3"/"\&lt;img src=x onerror=alert(2)\&gt;"/g' \
    -e 's/"tip"/"tip \&quot;quoted\&quot; \&amp; \&lt;b\&gt;"/g' \
    "$repo/crates/zd-kinematics/robots/planar5.urdf" > "$hostile/arm.urdf"
name="$hostile/<img src=x onerror=alert(3)> \"quoted\".toml"
sed -e "s|^urdf = .*|urdf = \"arm.urdf\"|" -e 's/^duration = .*/duration = 2.0/' \
    "$repo/scenarios/example1.toml" > "$name"
"$zd" track "$name" --html "$out/hostile.html" > /dev/null || [ $? -eq 1 ]

# Meshes: the planar arm with a visual STL on its odd links and an OBJ on
# its even ones, under a package laid out around its URDF.
pkg="$out/mesh/zdtest"
mkdir -p "$pkg/urdf" "$pkg/meshes"
cat > "$pkg/meshes/tet.stl" <<'STL'
solid tet
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0.8 0 0
  vertex 0 0.1 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 0 0 0.1
  vertex 0.8 0 0
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0.1 0
  vertex 0 0 0.1
 endloop
endfacet
facet normal 1 1 1
 outer loop
  vertex 0.8 0 0
  vertex 0 0 0.1
  vertex 0 0.1 0
 endloop
endfacet
endsolid tet
STL
printf 'v 0 -0.05 -0.05\nv 0.8 -0.05 -0.05\nv 0.8 0.05 -0.05\nv 0 0.05 -0.05\nv 0 0 0.05\nv 0.8 0 0.05\nf 1 2 3\nf 1 3 4\nf 1 2 6 5\nf 4 3 6 5\n' > "$pkg/meshes/bar.obj"
visual() { echo "<link name=\"$1\"><visual><geometry><mesh filename=\"package://zdtest/meshes/$2\"/></geometry></visual></link>"; }
sed -e "s|<link name=\"link1\"/>|$(visual link1 tet.stl)|" -e "s|<link name=\"link2\"/>|$(visual link2 bar.obj)|" \
    -e "s|<link name=\"link3\"/>|$(visual link3 tet.stl)|" -e "s|<link name=\"link4\"/>|$(visual link4 bar.obj)|" \
    "$repo/crates/zd-kinematics/robots/planar5.urdf" > "$pkg/urdf/arm.urdf"
sed -e "s|^urdf = .*|urdf = \"$pkg/urdf/arm.urdf\"|" -e 's/^duration = .*/duration = 2.0/' \
    -e 's/^algorithms = .*/algorithms = ["ZD-III"]/' "$repo/scenarios/example1.toml" > "$out/mesh/arm.toml"
"$zd" track "$out/mesh/arm.toml" --html "$out/meshes.html" > /dev/null || [ $? -eq 1 ]
grep -q '"geometry":"visual"' "$out/meshes.html" || { echo "meshes.html: the meshes were not embedded"; exit 1; }

for page in "$out"/*.html; do
    echo "$(basename "$page"): $(stat -c %s "$page") bytes"
done
node "$here/check.mjs" "$out" "$out"/*.html
echo "screenshots in $out"
