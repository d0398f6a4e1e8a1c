#!/usr/bin/env python3
"""How well the one-leg-stand reward ranks a batch's samples along the way to the stand.

  PYTHONPATH=build/release/python /usr/bin/python3 scripts/nao-rank-vs-direction.py OUT [--by N]

OUT holds run folders seed-S (5-iteration screens or full runs). u is the successful samples' mean
displacement over the leg joints (as in nao-success-direction.py, whose helpers this reads). For
the runs with a successful sample within N rollouts (fast) and the others (slow), per iteration
before a run's first success: the mean over runs of the Spearman correlation, among the batch's
upright samples (head >= 0.95), between the displacement along u and the return, rf's corner
mean and lowest corner; the samples' spread along u; the share that falls (head < 0.9). Then the
correlations of the return with its own terms (head, rf, lf) and of head and lf with u.
"""
import glob
import importlib.util
import math
import os
import statistics
import sys

import lsps

spec=importlib.util.spec_from_file_location("sd", os.path.join(os.path.dirname(os.path.abspath(__file__)), "nao-success-direction.py")); sd=importlib.util.module_from_spec(spec); spec.loader.exec_module(sd)
names=sd.joint_names(); legs=[names.index(n) for n in names if "Hip" in n or "Knee" in n or "Ankle" in n]
BY = int(sys.argv[sys.argv.index("--by") + 1]) if "--by" in sys.argv else 100
runs=[g for g in sorted(glob.glob(sys.argv[1]+"/seed-*")) if not g.endswith(".log")]
data={}; succ=[]
for r in runs:
    for e in lsps.read_rollout_log(r+"/rollouts.lsrl"):
        if e.kind!="sample" or not e.usable: continue
        d=[a-b for a,b in zip(e.q_cmd_rad[-1], e.start_q_cmd_rad)]
        if e.task_success: succ.append(d)
        data.setdefault(r,[]).append((e.iteration,d,dict(e.metrics),e.terminal_reward,e.task_success))
ms=[statistics.fmean(s[j] for s in succ) for j in range(25)]
nrm=math.sqrt(sum(ms[j]**2 for j in legs)); u={j:ms[j]/nrm for j in legs}
def rank(x):
    o=sorted(range(len(x)),key=lambda i:x[i]); r=[0]*len(x)
    for k,i in enumerate(o): r[i]=k
    return r
def sp(a,b):
    if len(a)<4: return float('nan')
    return statistics.correlation(rank(a),rank(b))
for grp in ("fast","slow"):
  for it in range(5):
    cs=[];cm=[];cl=[];tilt=[];sdu=[];falls=[]
    for r,b in data.items():
        fast=any(x[4] for x in b[:BY])
        if (grp=="fast")!=fast: continue
        bb=[x for x in b if x[0]==it and not x[4]]
        if any(x[4] for x in b if x[0]<it): continue
        up=[x for x in bb if x[2]["head_fraction"]>=0.95]
        p=[sum(u[j]*x[1][j] for j in legs) for x in up]
        if len(up)>=4:
            cs.append(sp(p,[x[3] for x in up])); cm.append(sp(p,[x[2]["right_foot_m"] for x in up])); cl.append(sp(p,[x[2]["right_foot_min_m"] for x in up]))
        pall=[sum(u[j]*x[1][j] for j in legs) for x in bb]
        if len(pall)>2: sdu.append(statistics.pstdev(pall))
        falls.append(sum(x[2]["head_fraction"]<0.9 for x in bb)/max(1,len(bb)))
        tilt.append(statistics.fmean(x[2]["right_foot_m"] for x in up) if up else float('nan'))
    print(grp,it,"runs",len(cs),"spearman R %.2f rfmean %.2f rflow %.2f | sd along u %.3f falls %.2f upright rf mean %.4f"%(statistics.fmean(cs),statistics.fmean(cm),statistics.fmean(cl),statistics.fmean(sdu),statistics.fmean(falls),statistics.fmean([t for t in tilt if t==t])))
print()
for grp in ("fast","slow"):
  for it in range(4):
    acc={k:[] for k in ["h~u","lf~u","R~h","R~rf","R~lf","R~rflow"]}; hs=[]
    for r,b in data.items():
        fast=any(x[4] for x in b[:BY])
        if (grp=="fast")!=fast: continue
        if any(x[4] for x in b if x[0]<it): continue
        up=[x for x in b if x[0]==it and not x[4] and x[2]["head_fraction"]>=0.95]
        if len(up)<5: continue
        p=[sum(u[j]*x[1][j] for j in legs) for x in up]
        R=[x[3] for x in up]; h=[min(x[2]["head_height_m"],0.4455) for x in up]; lf=[x[2]["left_foot_m"] for x in up]
        rf=[x[2]["right_foot_m"] for x in up]; rl=[x[2]["right_foot_min_m"] for x in up]
        for k,(a,c) in {"h~u":(h,p),"lf~u":(lf,p),"R~h":(R,h),"R~rf":(R,rf),"R~lf":(R,lf),"R~rflow":(R,rl)}.items():
            if len(set(a))>1 and len(set(c))>1: acc[k].append(sp(a,c))
        hs.append(sum(x[2]["head_height_m"]>=0.4455 for x in up)/len(up))
    print(grp,it," ".join("%s %.2f"%(k,statistics.fmean(v)) for k,v in acc.items()), "share head at clip %.2f"%statistics.fmean(hs))
