# SPDX-License-Identifier: GPL-2.0-or-later
# The table per configuration of pipelines/study-fjphi.sh (summary.tsv): the
# UCS (the updated geometry's largest axial stress at S = 0, uniaxial-axial),
# the tensile strength T (calibrate --predict's direct tension test, the
# tension tables of OUT/NAME-tension), UCS / T of the means and per seed, the
# seeds with UCS / T >= 8, the envelope of the seeds' mean peaks (envelope.tsv,
# seed "mean"), the seeds with q > 1 and their q, the runs' verdicts, and the
# median CPU of load-step.
# usage: study-fjphi-summary.py OUT "SEED..." NAME=OPTS...
import math
import os
import statistics as st
import sys

out, seeds = sys.argv[1], sys.argv[2].split()
cfgs = [c.split('=')[0] for c in sys.argv[3:]]


def tsv(p):
    r = [line.rstrip('\n').split('\t') for line in open(p)]
    return [dict(zip(r[0], x)) for x in r[1:]]


def ms(v):
    v = [x for x in v if not math.isnan(x)]
    if not v:
        return float('nan'), float('nan')
    return st.mean(v), (st.stdev(v) if len(v) > 1 else 0.0)


runs, env = tsv(out + '/runs.tsv'), tsv(out + '/envelope.tsv')
print('config\tseeds\tucs\tucs_sd\tT\tT_sd\tucs_over_T_of_means\tucs_over_T_per_seed\t'
      'ucs_over_T_per_seed_sd\tseeds_ratio_ge_8\tq_of_mean_peaks\tphi_of_mean_peaks_deg\t'
      'ucs_fit_of_mean_peaks\tseeds_q_gt_1\tq_per_seed\tverdicts\tcpu_median_s')
for c in cfgs:
    T = {}
    p = '%s/%s-tension/tables/seeds.tsv' % (out, c)
    if os.path.exists(p):
        sm = open('%s/%s-tension/summary.txt' % (out, c)).read()
        if 'seeds_left_out' not in sm:  # specimen i is the i-th seed
            T = {seeds[int(r['specimen'])]: float(r['tensile']) for r in tsv(p)}
    u = {r['seed']: float(r['peak_stress']) for r in runs
         if r['config'] == c and r['S'] == '0' and r['peak_stress'] != '-'}
    sd = [s for s in seeds if s in u]
    if not sd:
        continue
    um, us = ms([u[s] for s in sd])
    tm, ts = ms([T.get(s, float('nan')) for s in sd])
    rr = [u[s] / T[s] for s in sd if s in T]
    rm, rs = ms(rr)
    e = {r['seed']: r for r in env if r['config'] == c}
    qs = [float(e[s]['q']) for s in sd if s in e and e[s]['q'] != 'nan']
    mean = e.get('mean', {})
    v = [r['verdict'] for r in runs if r['config'] == c]
    cpu = [float(r['cpu_s']) for r in runs if r['config'] == c and r['cpu_s'] not in ('-', '')]
    print('%s\t%d\t%.4g\t%.3g\t%.4g\t%.3g\t%.3g\t%.3g\t%.3g\t%d of %d\t%s\t%s\t%s\t%d of %d\t%s\t%s\t%.3g'
          % (c, len(sd), um, us, tm, ts, um / tm, rm, rs, sum(x >= 8 for x in rr), len(rr),
             mean.get('q', '-'), mean.get('phi_deg', '-'), mean.get('ucs_fit', '-'),
             sum(q > 1 for q in qs), len(qs), ','.join('%.2f' % q for q in qs),
             ','.join('%s %d' % (k, v.count(k)) for k in sorted(set(v))),
             st.median(cpu) if cpu else float('nan')))
