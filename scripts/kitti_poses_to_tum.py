#!/usr/bin/python3
"""KITTI odometry ground truth as TUM: kitti_poses_to_tum.py SEQ_DIR POSES_TXT OUT.tum [OFFSET_S]
Stamps are times.txt (+ OFFSET_S: the Open3D peer of ../shared/tools/peers stamps KITTI sweeps 1700000000 s later),
poses are camera 0's 3x4 rows. Used to evaluate the peer beside `thermomap-cli run` (docs/tracking.md)."""
import sys
import numpy as np

seq, poses, out = sys.argv[1:4]
offset = float(sys.argv[4]) if len(sys.argv) > 4 else 0.0
times = [float(x) for x in open(seq + '/times.txt') if x.strip()]
rows = [np.array([float(v) for v in l.split()]).reshape(3, 4) for l in open(poses) if l.strip()]
assert len(times) == len(rows), 'times.txt and poses differ in length'


def quat(R):  # x y z w
    w = np.sqrt(max(0.0, 1 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    x = np.copysign(np.sqrt(max(0.0, 1 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    q = np.array([x, y, z, w])
    return q / np.linalg.norm(q)


with open(out, 'w') as f:
    for t, T in zip(times, rows):
        q = quat(T[:, :3])
        f.write('%.9f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n' % ((t + offset,) + tuple(T[:, 3]) + tuple(q)))
