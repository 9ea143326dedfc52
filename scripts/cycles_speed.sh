#!/usr/bin/env bash
# scripts/cycles_speed.sh DATASETS [options] -- the forward renderer's speed against Blender Cycles
# (docs/render_cycles_speed.md): for each scene, Cycles renders a --ref-spp reference of each chosen frame and a
# sample-count sweep (scripts/cycles_speed.py), ltcir renders the same frames, `ltcir eval` gives everyone's
# object PSNR against the Cycles reference, and scripts/cycles_speed_report.py prints the tables (markdown).
#
#   DATASETS            the Blender datasets folder (holds sphere_tiles/, suzanne_tiles/)
#   --scenes "A B"      scenes (default "sphere_tiles suzanne_tiles")
#   --frames LIST       frame indices of the split (default 0,1,2,3,4,5,6,7)
#   --split S           test (default) or relight
#   --out DIR           working folder (default: a new mktemp -d folder; EXRs go there, never into the repo)
#   --ltcir PATH        the ltcir binary (default build/bin/ltcir of this checkout)
#   --blender PATH      default blender
#   --threads N         Cycles' threads and ltcir's second worker count (default 2; ltcir runs 1 and N workers,
#                       and the frame 4 times on 1 worker for its CPU seconds per frame)
#   --repeats R         R timing passes (Cycles' sweep, then ltcir, each pass); the fastest is kept (default 3)
#   --ref-spp N         default 1024
#   --spp LIST          default 4,8,16,32,64,128,256
#   --light-budget K    ltcir's adaptive light (default 1280)
#   --skip-cycles       reuse the Cycles renders and timings already in --out (ltcir and the report only)
# Shadows for ltcir follow the scene's gt.json ("off" for sphere_tiles, "on" for suzanne_tiles).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/.." && pwd)"
usage() { sed -n '2,21p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit "${1:-2}"; }
[ $# -ge 1 ] || usage
case "$1" in -h|--help) usage 0 ;; esac
data="$(cd "$1" && pwd)"; shift
scenes="sphere_tiles suzanne_tiles"; frames="0,1,2,3,4,5,6,7"; split=test; out=""; ltcir="$repo/build/bin/ltcir"
blender=blender; threads=2; repeats=3; ref_spp=1024; spp="4,8,16,32,64,128,256"; budget=1280; skip_cycles=0
while [ $# -gt 0 ]; do
  case "$1" in
    --scenes) scenes="$2"; shift 2 ;;
    --frames) frames="$2"; shift 2 ;;
    --split) split="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --ltcir) ltcir="$2"; shift 2 ;;
    --blender) blender="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --ref-spp) ref_spp="$2"; shift 2 ;;
    --spp) spp="$2"; shift 2 ;;
    --light-budget) budget="$2"; shift 2 ;;
    --skip-cycles) skip_cycles=1; shift ;;
    -h|--help) usage 0 ;;
    *) echo "cycles_speed.sh: unknown option $1" >&2; usage ;;
  esac
done
[ -x "$ltcir" ] || { echo "cycles_speed.sh: no ltcir at $ltcir (build first, or --ltcir)" >&2; exit 1; }
[ -n "$out" ] || out="$(mktemp -d -t ltcir-cycles-speed.XXXXXX)"
mkdir -p "$out"; out="$(cd "$out" && pwd)"
now() { date +%s.%N; }
# CPU time stolen by the hypervisor (other guests), from /proc/stat: "total steal" jiffies; percent since a mark
steal() { awk '/^cpu / { t = 0; for (i = 2; i <= NF; i++) t += $i; print t, $9 }' /proc/stat; }
steal_since() { steal | awk -v m="$1" 'BEGIN { split(m, a, " ") } { d = $1 - a[1]; p = 0; if (d > 0) p = 100 * ($2 - a[2]) / d; printf "%.1f", p }'; }
echo "cycles_speed.sh: working folder $out"
{
  echo "date $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "host $(uname -srm)"
  echo "cpu $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//') x $(nproc)"
  echo "blender $("$blender" --version 2>/dev/null | head -1)"
  echo "ltcir $("$ltcir" version 2>/dev/null | head -1)"
  echo "threads $threads repeats $repeats ref_spp $ref_spp spp $spp budget $budget frames $frames split $split"
} > "$out/machine.txt"
for s in $scenes; do
  sd="$data/$s"; od="$out/$s"
  mkdir -p "$od"
  shadows="$(sed -n 's/.*"shadows": *"\([a-z]*\)".*/\1/p' "$sd/gt.json")"; shadows="${shadows:-on}"
  env=env_train.exr; [ "$split" = relight ] && env=env_relight.exr
  echo "$s shadows $shadows env $env" >> "$out/machine.txt"
  # Passes: pass 0 renders Cycles' references and the sweep's EXRs; every pass times Cycles' sweep and then ltcir,
  # so both see the same stretch of the shared machine's load (the fastest of the passes is reported).
  for ((r = 0; r < repeats; r++)); do
    if [ "$skip_cycles" = 0 ]; then
      echo "cycles_speed.sh: $s: pass $r: Cycles (load $(cut -d' ' -f1-3 /proc/loadavg))"
      extra=(); [ "$r" -gt 0 ] && extra=(--skip-ref --no-write)
      st0="$(steal)"
      "$blender" -b --factory-startup -t "$threads" -P "$here/cycles_speed.py" -- --scene "$sd" --out "$od" \
        --split "$split" --env "$env" --frames "$frames" --ref-spp "$ref_spp" --spp "$spp" --threads "$threads" \
        --timings "timings_r$r.json" "${extra[@]}" > "$od/blender_r$r.log" 2>&1 \
        || { tail -20 "$od/blender_r$r.log" >&2; exit 1; }
      echo "$s pass $r cycles cpu_steal_percent $(steal_since "$st0") load $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/machine.txt"
    fi
    if [ "$r" = 0 ]; then
      rm -rf "$od/cams" "$od/ltcir" "$od/ltcir_runs"; mkdir -p "$od/cams" "$od/ltcir_runs"
      n="$(sed -n 's/.*"file_path".*/x/p' "$od/ref/transforms.json" | wc -l)"
      : > "$od/ltcir_times.txt"
      for ((k = 0; k < n; k++)); do
        # a one-frame cameras file (the header of ref/transforms.json and its k-th frame), and the same frame
        # 4 times: the CPU time of that run less the one-frame run's is 3 frames' rendering (and writing)
        python3 - "$od/ref/transforms.json" "$k" "$od/cams/f$k.json" "$od/cams/f${k}x4.json" <<'EOF'
import json, sys
t = json.load(open(sys.argv[1])); k = int(sys.argv[2])
t["frames"] = [t["frames"][k]]
json.dump(t, open(sys.argv[3], "w"), indent=1)
t["frames"] = t["frames"] * 4
json.dump(t, open(sys.argv[4], "w"), indent=1)
EOF
      done
    fi
    # ltcir: one run per frame (its frames_seconds is that frame's rendering), 1 and $threads workers, and the
    # 4-copy run with 1 worker (for the CPU seconds of a frame)
    echo "cycles_speed.sh: $s: pass $r: ltcir, shadows $shadows (load $(cut -d' ' -f1-3 /proc/loadavg))"
    st0="$(steal)"
    for ((k = 0; k < n; k++)); do
      for w in 1 "$threads" "1x4"; do
        cams="$od/cams/f$k.json"; nw="$w"
        [ "$w" = 1x4 ] && { cams="$od/cams/f${k}x4.json"; nw=1; }
        rd="$od/ltcir_runs/f${k}_w${w}_r$r"
        t0="$(now)"
        TIMEFORMAT="%U %S"
        cpu="$( { time "$ltcir" render --mesh "$sd/gt.glb" --env "$sd/$env" --cameras "$cams" \
          --out "$rd" --light-budget "$budget" --shadows "$shadows" --threads "$nw" --quiet > "$rd.log" 2>&1 ; } \
          2>&1 )" || { cat "$rd.log" >&2; exit 1; }
        t1="$(now)"
        fs="$(sed -n 's/^frames_seconds //p' "$rd.log")"
        fit="$(sed -n 's/^light .* in \([0-9.e+-]*\) s:.*/\1/p' "$rd.log")"
        echo "frame $k workers $w rep $r frames_seconds $fs fit_seconds $fit process_seconds $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.4f", b - a }') process_cpu_seconds $(echo "$cpu" | awk '{ printf "%.3f", $1 + $2 }') load $(cut -d' ' -f1 /proc/loadavg)" >> "$od/ltcir_times.txt"
      done
    done
    echo "$s pass $r ltcir cpu_steal_percent $(steal_since "$st0") load $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/machine.txt"
  done
  mkdir -p "$od/ltcir"
  for ((k = 0; k < n; k++)); do cp -r "$od/ltcir_runs/f${k}_w${threads}_r0/." "$od/ltcir/"; done
  # the Cycles reference against the dataset's own 256-sample frames: the scene set-up check
  rm -rf "$od/dataset"; mkdir -p "$od/dataset"
  cp "$od/ref/transforms.json" "$od/dataset/"
  (cd "$sd" && sed -n 's/.*"file_path": *"\([^"]*\)".*/\1/p' "$od/ref/transforms.json" | while read -r p; do
     p="${p#./}"; case "$p" in *.exr) ;; *) p="$p.exr" ;; esac
     mkdir -p "$od/dataset/$(dirname "$p")"; cp "$p" "$od/dataset/$p"; done)
  "$ltcir" eval --pred "$od/ref" --ref "$od/dataset/transforms.json" --json > "$od/eval_ref_vs_dataset.json"
  for d in "$od"/spp[0-9]*; do
    "$ltcir" eval --pred "$d" --ref "$od/ref/transforms.json" --json > "$od/eval_$(basename "$d").json"
  done
  "$ltcir" eval --pred "$od/ltcir" --ref "$od/ref/transforms.json" --json > "$od/eval_ltcir.json"
  "$ltcir" eval --pred "$od/ltcir" --ref "$od/dataset/transforms.json" --json > "$od/eval_ltcir_vs_dataset.json"
done
uptime >> "$out/machine.txt"
python3 "$here/cycles_speed_report.py" "$out" $scenes | tee "$out/report.md"
echo "cycles_speed.sh: report in $out/report.md"
