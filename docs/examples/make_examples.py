"""Make the example inputs the documentation's commands read (docs/examples/README.md).

    python docs/examples/make_examples.py

writes docs/examples/log.csv (a recorded motion to import) and docs/examples/imu_log.csv
(the IMU on the rig's platform while it runs the validation path), each from a profile
psr makes, plus noise and, for the IMU, a delay and a mounting offset. The seed is fixed:
the same files every time (to the last digit, with the same numpy).
"""

from pathlib import Path
import subprocess
import sys
import tempfile

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
rng = np.random.default_rng(23)


def psr(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "psr", "--quiet", *args], cwd=ROOT, check=True)


with tempfile.TemporaryDirectory() as tmp:
    boat, validation = Path(tmp) / "boat.csv", Path(tmp) / "validation.csv"
    # A minute of a gentle sea, as a motion logger on a boat would record it (10 Hz).
    psr("profile", "boat", "--sea-state", "3", "--duration", "60", "--fit", "scale", "--out", str(boat))
    psr("profile", "validation", "--out", str(validation))
    from psr.profile import read_profile

    b, v = read_profile(boat), read_profile(validation)

# log.csv: the boat's motion on the 10 Hz tick grid with the logger's noise (0.05 deg,
# 1 mm), so `psr profile import` reads it with or without --resample.
noise = rng.normal(0.0, 1.0, (len(b.t_s), 3)) * (0.05, 0.05, 0.001)
with open(HERE / "log.csv", "w") as f:
    f.write("t_s,roll_deg,pitch_deg,heave_m\n")
    for t, r, p, h in zip(b.t_s, b.roll_deg + noise[:, 0], b.pitch_deg + noise[:, 1], b.heave_m + noise[:, 2]):
        f.write(f"{t:.1f},{r:.4f},{p:.4f},{h:.5f}\n")

# imu_log.csv: an IMU sampled at 25 Hz on its own clock, started 3.0 s before the rig
# (so the motion arrives 3 s late), mounted 0.4 deg off in roll and -0.3 deg in pitch,
# with 0.1 deg of noise; the 5 s after the path ends stay at its last pose.
DELAY_S, HZ = 3.0, 25.0
t = np.arange(0.0, v.t_s[-1] + DELAY_S + 5.0, 1.0 / HZ)
roll = np.interp(t - DELAY_S, v.t_s, v.roll_deg) + 0.4 + rng.normal(0.0, 0.1, len(t))
pitch = np.interp(t - DELAY_S, v.t_s, v.pitch_deg) - 0.3 + rng.normal(0.0, 0.1, len(t))
with open(HERE / "imu_log.csv", "w") as f:
    f.write("time_ms,roll_deg,pitch_deg\n")
    for row in zip(t * 1000.0, roll, pitch):
        f.write("{:.0f},{:.3f},{:.3f}\n".format(*row))
print(f"wrote {HERE / 'log.csv'} ({len(b.t_s)} rows) and {HERE / 'imu_log.csv'} ({len(t)} rows)")
