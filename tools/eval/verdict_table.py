"""Table of detection verdicts against the truth (tools/eval-detect-verdict.sh).

usage: verdict_table.py OUT_DIR SIM_DEV_DIR
"""
import json,glob,sys,numpy as np
D, S = sys.argv[1], sys.argv[2]
tab=[]; conf_wrong=[]
for f in sorted(glob.glob(D+'/*-*-*.report.json')):
    b=f[:-12]; name=b.split('/')[-1]; r=json.load(open(f)); e=json.load(open(b+'.err.json'))
    parts=name.split('-'); subj='-'.join(parts[:2]); expr=parts[2]; model=parts[3]
    gt=json.load(open(f'{S}/{subj}/gt/{expr}.landmarks.gt.json'))
    snapped=set(gt['snapping']['material']['snapped'])
    seen={k:v for k,v in e['per_point'].items() if k not in snapped}
    mean_seen=float(np.mean(list(seen.values()))); max_seen=max(seen.values())
    sure=bool(r['verdict']['sure'])
    real=subj.startswith('spacetime')
    good = (mean_seen<=3 and max_seen<=15) if real else (mean_seen<=2.0 and max_seen<=10)
    tab.append((subj,expr,model,mean_seen,max_seen,r['fit_rms']/r['face_size'],sure,good))
    if sure and not good: conf_wrong.append((name,round(mean_seen,2),round(max_seen,1), max(seen,key=seen.get)))
n=len(tab)
print(f'detections {n}: sure {sum(t[6] for t in tab)}, goal met on the seen points {sum(t[7] for t in tab)}; sure and right {sum(t[6] and t[7] for t in tab)}, not sure but right {sum((not t[6]) and t[7] for t in tab)}, sure but wrong {len(conf_wrong)}: {conf_wrong}')
for m in ['ict','sfm']:
  for s in ['ict-s001','ict-s002','ict-s003','sfm-s001','spacetime-s001']:
    rows=[t for t in tab if t[0]==s and t[2]==m]
    print(f'| {s} | {m.upper()} | '+'; '.join(f"{t[1]} {t[3]:.2f}/{t[4]:.1f} {'sure' if t[6] else '**not sure**'}" for t in rows)+' |')

# Does the per-point confidence mean something? On the sure fits' seen points: the chance that a
# wrong point (over 3 mm, over 5 mm) is rated lower than a right one (0.5 = no better than chance),
# and how wrong the points below and above confidence 0.5 are.
C, E = [], []
for f in sorted(glob.glob(D + '/*-*-*.report.json')):
    b = f[:-12]; name = b.split('/')[-1]; r = json.load(open(f))
    if not r['verdict']['sure']:
        continue
    e = json.load(open(b + '.err.json')); parts = name.split('-'); subj = '-'.join(parts[:2]); expr = parts[2]
    snapped = set(json.load(open(f'{S}/{subj}/gt/{expr}.landmarks.gt.json'))['snapping']['material']['snapped'])
    for k, v in r['points'].items():
        if k not in snapped:
            C.append(v['confidence']); E.append(e['per_point'][k])
C, E = np.array(C), np.array(E)
for thr in (3, 5):
    bad = E > thr
    if bad.any() and (~bad).any():
        b, g = C[bad], C[~bad]
        auc = np.mean(b[:, None] < g[None, :]) + 0.5 * np.mean(b[:, None] == g[None, :])
        print(f'confidence: a point over {thr} mm is rated below a right one with probability {auc:.2f} ({bad.sum()} of {len(E)} seen points)')
lo = C < 0.5
print(f'points rated under 0.5: {lo.sum()}, {np.mean(E[lo] > 3) * 100:.0f} % of them over 3 mm (mean {E[lo].mean():.2f} mm); '
      f'at 0.5 or more: {(~lo).sum()}, {np.mean(E[~lo] > 3) * 100:.0f} % over 3 mm (mean {E[~lo].mean():.2f} mm)')
