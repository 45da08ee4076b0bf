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
