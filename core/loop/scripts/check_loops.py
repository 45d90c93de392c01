#!/usr/bin/env python3
"""Check a run's accepted loops against the simulator's ground truth (issue 6's loop targets).

  check_loops.py SESSION/groundtruth.tum RUN/loops.csv [--min-gap-s 30] [--radius-m 3] [--max-angle-deg 45]
                 [--min-length-m 20] [--max-error-m 1.0] [--max-error-deg 3]

True revisits: ground-truth camera poses within --radius-m of a pose at least --min-gap-s earlier whose optical
axis points within --max-angle-deg the same way (a forward camera cannot close an opposite-direction pass);
consecutive such poses form one revisit, its length the path driven along it. Every revisit longer than
--min-length-m must contain (by the current keyframe's stamp) at least one accepted loop. A loop is false when its
relative pose T_cand_cur differs from the ground truth's by more than --max-error-m or --max-error-deg.
Prints one line per revisit and per loop, then a summary; exit status 1 if a revisit was missed or a loop is
false, 0 otherwise. Needs numpy.
"""
import argparse
import csv
import sys

import numpy as np


def quat_to_R(x, y, z, w):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def load_tum(path):
    rows = [l.split() for l in open(path) if l.strip() and not l.startswith('#')]
    a = np.array([[float(v) for v in r[:8]] for r in rows])
    return a[:, 0], a[:, 1:4], np.array([quat_to_R(*q) for q in a[:, 4:8]])


def pose_at(stamps, P, R, t):
    i = int(np.argmin(np.abs(stamps - t)))
    T = np.eye(4)
    T[:3, :3] = R[i]
    T[:3, 3] = P[i]
    return T, abs(stamps[i] - t)


def revisits(stamps, P, R, min_gap_s, radius_m, max_angle_deg, min_length_m):
    """[(t_start, t_end, length_m, t_earlier_start)] of same-direction revisits longer than min_length_m."""
    axis = R[:, :, 2]  # optical axis (camera z) in the world
    cos_max = np.cos(np.radians(max_angle_deg))
    step = np.concatenate([[0.0], np.linalg.norm(np.diff(P, axis=0), axis=1)])
    hit = np.zeros(len(stamps), bool)
    earlier = np.full(len(stamps), -1)
    for i in range(len(stamps)):
        old = stamps < stamps[i] - min_gap_s
        if not old.any():
            continue
        d = np.linalg.norm(P[old] - P[i], axis=1)
        same = axis[old] @ axis[i] >= cos_max
        ok = np.where((d <= radius_m) & same)[0]
        if len(ok):
            hit[i] = True
            earlier[i] = ok[np.argmin(d[ok])]
    out = []
    i = 0
    while i < len(stamps):
        if not hit[i]:
            i += 1
            continue
        j = i
        while j + 1 < len(stamps) and hit[j + 1]:
            j += 1
        length = step[i + 1:j + 1].sum()
        if length > min_length_m:
            out.append((stamps[i], stamps[j], length, stamps[earlier[i]]))
        i = j + 1
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('groundtruth')
    ap.add_argument('loops')
    ap.add_argument('--min-gap-s', type=float, default=30.0)
    ap.add_argument('--radius-m', type=float, default=3.0)
    ap.add_argument('--max-angle-deg', type=float, default=45.0)
    ap.add_argument('--min-length-m', type=float, default=20.0)
    ap.add_argument('--max-error-m', type=float, default=1.0)
    ap.add_argument('--max-error-deg', type=float, default=3.0)
    a = ap.parse_args()

    stamps, P, R = load_tum(a.groundtruth)
    loops = list(csv.DictReader(open(a.loops)))
    false_loops = 0
    worst_m = worst_deg = 0.0
    for l in loops:
        Tc, _ = pose_at(stamps, P, R, float(l['current_stamp_s']))
        Tk, _ = pose_at(stamps, P, R, float(l['candidate_stamp_s']))
        true = np.linalg.inv(Tk) @ Tc
        M = np.eye(4)
        M[:3, :3] = quat_to_R(float(l['qx']), float(l['qy']), float(l['qz']), float(l['qw']))
        M[:3, 3] = [float(l['tx']), float(l['ty']), float(l['tz'])]
        E = np.linalg.inv(true) @ M
        err_m = float(np.linalg.norm(E[:3, 3]))
        err_deg = float(np.degrees(np.arccos(np.clip((np.trace(E[:3, :3]) - 1) / 2, -1, 1))))
        worst_m, worst_deg = max(worst_m, err_m), max(worst_deg, err_deg)
        bad = err_m > a.max_error_m or err_deg > a.max_error_deg
        false_loops += bad
        print('loop kf %s -> %s: true |t| %.2f m, error %.3f m %.3f deg%s' %
              (l['current_kf'], l['candidate_kf'], np.linalg.norm(true[:3, 3]), err_m, err_deg, '  FALSE' if bad else ''))

    missed = 0
    revs = revisits(stamps, P, R, a.min_gap_s, a.radius_m, a.max_angle_deg, a.min_length_m)
    for (t0, t1, length, t_old) in revs:
        n = sum(1 for l in loops if t0 - 1.0 <= float(l['current_stamp_s']) <= t1 + 1.0)
        missed += n == 0
        print('revisit %.1f..%.1f s (%.0f m, first seen %.1f s): %d accepted loop(s)%s' %
              (t0 - stamps[0], t1 - stamps[0], length, t_old - stamps[0], n, '  MISSED' if n == 0 else ''))
    print('summary: revisits > %.0f m: %d, with a loop: %d, missed: %d; loops: %d, false: %d '
          '(worst error %.3f m, %.3f deg)' % (a.min_length_m, len(revs), len(revs) - missed, missed, len(loops),
                                              false_loops, worst_m, worst_deg))
    return 1 if missed or false_loops else 0


if __name__ == '__main__':
    sys.exit(main())
