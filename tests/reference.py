"""An independent numpy restatement of the equations of docs/model.md, for checking the
CasADi model.

Written from docs/model.md directly, independently of psr.model: the tests compare the two.
"""

import numpy as np

ANGLES = np.radians([90.0, -30.0, 210.0])
T = np.stack([np.cos(ANGLES), np.sin(ANGLES), np.zeros(3)], axis=1)


def sliders(h, r=1.0):
    s = r * T.copy()
    s[:, 2] = h
    return s


def residual(c, h, r, l, d):
    """Eqs. 1-3 for corners c (3, 3) and heights h (3,)."""
    s = sliders(h, r)
    out = []
    for i in range(3):
        out.append(np.dot(s[i] - c[i], s[i] - c[i]) - l * l)
    for j, k in ((1, 2), (2, 0), (0, 1)):
        out.append(np.dot(c[j] - c[k], c[j] - c[k]) - d * d)
    for i, (j, k) in enumerate(((1, 2), (2, 0), (0, 1))):
        out.append(np.dot(s[i] - c[i], c[j] - c[k]))
    return np.array(out)


def pose(c, h, r, l, gamma_deg):
    """Roll, pitch, yaw (deg), centre, ball-joint angles (deg) per docs/model.md."""
    s = sliders(h, r)
    p = c.mean(axis=0)
    z = np.cross(c[0] - c[2], c[0] - c[1])
    z /= np.linalg.norm(z)
    y = (c[0] - p) / np.linalg.norm(c[0] - p)
    roll = np.arcsin(z[0])
    pitch = -np.arcsin(z[1] / np.cos(roll))
    yaw = -np.arcsin(y[0] / np.cos(roll))
    g = np.radians(gamma_deg)
    beta = [np.degrees(np.arccos(np.dot(s[i] - c[i], np.sin(g) * T[i] + np.cos(g) * np.array([0, 0, 1])) / l))
            for i in range(3)]
    return np.degrees([roll, pitch, yaw]), p, np.array(beta)
