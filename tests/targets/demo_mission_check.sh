#!/usr/bin/env bash
# tests/targets/demo_mission_check.sh LTCIR OUT -- `ltcir demo --quick`, the mission end to end: Monte Carlo
# photographs of the procedural sphere, inversion, novel views and relighting; every output written, the table
# printed with PSNRs above floors (measured with margin), and the same numbers for the same seed.
set -u
ltcir=$1 out=$2
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out" && mkdir -p "$out" || fail "cannot make $out"
"$ltcir" demo --quick --quiet --out "$out/a" > "$out/a.txt" 2> "$out/a.err" || fail "demo: $(cat "$out/a.err")"
grep -q "^demo ok" "$out/a.txt" || fail "no 'demo ok'"
for f in demo.exr demo.png result.glb env.exr base_color.png metallic_roughness.png novel_views.png relit_views.png \
         environments.png novel/r_000.exr relit/r_003.exr; do
  [ -s "$out/a/$f" ] || fail "no $f"
done
"$ltcir" info "$out/a/result.glb" | grep -q "^textures 2" || fail "result.glb has no textures"
novel=$(awk -F'|' '/novel views \(training light\)/ { print $4 }' "$out/a.txt" | tr -dc '0-9.')
relit=$(awk -F'|' '/relit under the sunset/ { print $4 }' "$out/a.txt" | tr -dc '0-9.')
echo "novel $novel dB, relit $relit dB"
# --quick measured 25.47 / 30.59 dB on the development VM; the floors leave about 3 dB
awk -v n="$novel" -v r="$relit" 'BEGIN { exit !(n + 0 >= 22 && r + 0 >= 27.5) }' || fail "PSNR below the floors: $novel / $relit"
"$ltcir" demo --quick --quiet --out "$out/b" --threads 1 > "$out/b.txt" 2>&1 || fail "demo (1 thread) failed"
diff <(grep "^|" "$out/a.txt" | grep -v "time\|arena") <(grep "^|" "$out/b.txt" | grep -v "time\|arena") > /dev/null \
  || fail "1 and 2 workers print different tables (the arena differs by the workers' scratch only)"
cmp -s "$out/a/result.glb" "$out/b/result.glb" || fail "1 and 2 workers wrote different result.glb"
echo "ok"
