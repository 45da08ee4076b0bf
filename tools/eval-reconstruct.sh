#!/usr/bin/env bash
# Reconstruction from photos, measured. Usage: tools/eval-reconstruct.sh [OUT]  (default build/eval-reconstruct)
# 1. Imports the two shared models (ICT-FaceKit, Surrey Face Model) into the template.
# 2. sim-dev photo subjects: each photo reconstructed with its own model and with the other
#    one, with the scaled orthographic camera and with a perspective one at the simulator's
#    focal length; the 3D error after similarity alignment (../shared/tools/eval/eval_surface.py)
#    beside that model's mean face's, the reprojection error, the coefficient norm against the
#    model's 99 % region. Below the table, the floor: the truth's own coefficients in the same
#    model (tools/eval/oracle_face.py), scored alike.
# 3. The real photos of ../shared/data/photos: reconstructed with both models; reprojection
#    error per photo (all points, the 49 inner ones, the mouth's), the coefficient norm, the
#    strongest expressions, and renders from the front and the side (OUT/photos/*.png).
# Models are imported with their expressions (ICT's ARKit set, SFM's six); FACERIG_RECONSTRUCT_ARGS
# adds options to every reconstruct (e.g. "--no-expressions", "--sigma 0.02").
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$here/build/eval-reconstruct}"
shared="$here/../shared"
fr="$here/build/facerig"
source "$here/tools/eval/python.sh"
mkdir -p "$out/photos"
read -r -a args <<< "${FACERIG_RECONSTRUCT_ARGS:-}"
"$fr" model import --ict "$shared/data/ict" --expressions "$shared/data/ict/expressions" --max-modes 100 --quiet -o "$out/ict.glb" | sed 's/^/ICT: /'
"$fr" model import --sfm "$shared/data/sfm/sfm_shape_3448.bin" --expressions "$shared/data/sfm/expression_blendshapes_3448.bin" \
  --max-modes 100 --quiet -o "$out/sfm.glb" | sed 's/^/SFM: /'
echo
score() { "$PY" "$shared/tools/eval/eval_surface.py" "$1" "$2" | tail -1; }
oracle=()
echo "| photo | model | camera | 3D mean mm (p95) | mean face mm | lower by | reprojection px mean (max) | norm (99 %) | fit ms |"
echo "|---|---|---|---|---|---|---|---|---|"
for s in photo-ict-s001 photo-sfm-s001; do
  d="$shared/data/sim-dev/$s"
  own="${s#photo-}"; own="${own%%-*}"
  f=$("$PY" -c "import json; print(json.load(open('$d/gt/truth.json'))['camera']['fx'])")
  k=$("$PY" "$here/tools/eval/oracle_face.py" "$out/$own.glb" "$d/gt/truth.json" "$out/$s-oracle.obj")
  oracle+=("$s: the truth's first $k coefficients in the $own model: $(score "$out/$s-oracle.obj" "$d/gt/face.gt.obj")")
  for m in "$own" $([ "$own" = ict ] && echo sfm || echo ict); do
    base=$(score "$out/$m.glb" "$d/gt/face.gt.obj")
    for cam in orthographic perspective; do
      extra=(); [ $cam = perspective ] && extra=(--camera perspective --focal "$f")
      "$fr" reconstruct "$d/photo.png" --landmarks "$d/photo.pts" --model "$out/$m.glb" "${extra[@]}" "${args[@]}" --quiet \
        -o "$out/$s-$m-$cam.glb" --report "$out/$s-$m-$cam.json" >/dev/null
      r=$(score "$out/$s-$m-$cam.glb" "$d/gt/face.gt.obj")
      "$PY" - "$s" "$m" "$cam" "$r" "$base" "$out/$s-$m-$cam.json" <<'PY'
import json, sys
s, m, cam, r, base, rep = sys.argv[1:7]
r, base, rep = json.loads(r), json.loads(base), json.load(open(rep))
print(f"| {s} | {m} | {cam} | {r['mean']:.3f} ({r['p95']:.2f}) | {base['mean']:.3f} | {100 * (1 - r['mean'] / base['mean']):.0f} % | "
      f"{rep['reprojection_px']['mean']:.2f} ({rep['reprojection_px']['max']:.1f}) | "
      f"{rep['coefficient_norm']:.2f} ({rep['coefficient_norm_p99']:.2f}) | {rep['fit_ms']:.1f} |")
PY
    done
  done
done
echo
printf '%s\n' "${oracle[@]}"
echo
echo "| photo | model | landmarks | reprojection px mean (max) | inner 49 px | mouth px | share of eye distance | norm (99 %) | strongest expressions | yaw, pitch, roll | renders |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
photos=("$shared/data/photos/image_0010.png")
for p in "$shared"/data/photos/celebahq/*.jpeg "$shared"/data/photos/dlib/*.jpg; do photos+=("$p"); done
for p in "${photos[@]}"; do
  for pts in "${p%.*}".pts "${p%.*}"_face*.pts; do
    [ -f "$pts" ] || continue
    name=$(basename "${pts%.pts}")
    for m in ict sfm; do
      "$fr" reconstruct "$p" --landmarks "$pts" --model "$out/$m.glb" "${args[@]}" --quiet -o "$out/photos/$name-$m.glb" \
        --report "$out/photos/$name-$m.json" >/dev/null
      case "$name" in *_face0[1-9]) continue ;; esac  # renders of the first face of each dlib photo
      "$fr" render "$out/photos/$name-$m.glb" --view front --size 320x400 -o "$out/photos/$name-$m-front.png" >/dev/null
      "$fr" render "$out/photos/$name-$m.glb" --view left --size 320x400 -o "$out/photos/$name-$m-side.png" >/dev/null
    done
    "$PY" - "$name" "$out/photos/$name" <<'PY'
import json, sys
name, base = sys.argv[1:3]
for m in ('ict', 'sfm'):
    r = json.load(open(f'{base}-{m}.json'))
    pts = {l['ibug']: l['observed_px'] for l in r['landmarks']}
    eye = ((pts[37][0] - pts[46][0]) ** 2 + (pts[37][1] - pts[46][1]) ** 2) ** 0.5
    c = r['camera']
    err = {l['ibug']: l['error_px'] for l in r['landmarks']}
    # eos's 49 inner points: iBUG 18-68 without the inner mouth corners 61 and 65.
    inner = [e for k, e in err.items() if k >= 18 and k not in (61, 65)]
    mouth = [e for k, e in err.items() if k >= 49]
    ex = sorted(r.get('expressions', {}).items(), key=lambda t: -t[1])[:2]
    ex = ', '.join(f'{k} {v:.2f}' for k, v in ex if v >= 0.05) or 'none'
    rend = '' if name[-7:-2] == '_face' and name[-2:] != '00' else f'{name}-{m}-front.png, -side.png'
    print(f"| {name} | {m} | {len(pts)} | {r['reprojection_px']['mean']:.2f} ({r['reprojection_px']['max']:.1f}) | "
          f"{sum(inner) / len(inner):.2f} | {sum(mouth) / len(mouth):.2f} | "
          f"{100 * r['reprojection_px']['mean'] / eye:.1f} % | {r['coefficient_norm']:.2f} ({r['coefficient_norm_p99']:.2f}) | {ex} | "
          f"{c['yaw_deg']:.0f}, {c['pitch_deg']:.0f}, {c['roll_deg']:.0f} | {rend} |")
PY
  done
done
