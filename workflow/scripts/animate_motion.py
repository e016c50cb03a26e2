# The rig following a profile, as a GIF (paper Fig. 6b's simulator).
import numpy as np

import psr.joblog
import psr.plotting
from psr import motion
from psr.inverse import InverseSolver
from psr.config import rig_from_config

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
rig = rig_from_config(snakemake.params.rig, "the workflow's config", top6=next(iter(snakemake.input.top6), None),
                      validated=True)
solver = InverseSolver(rig, psr.joblog.lookup_table(snakemake.input.table, rig))
profile = motion.read_profile(snakemake.input.profile)
poses = solver.series(profile.roll_deg, profile.pitch_deg, profile.heave_m)
corners = np.array([p.corners_r.ravel() for p in poses])
heights = np.array([p.heights_r for p in poses])
# animation.fps frames per second of profile time, each frame at its sample's time: real time,
# whatever the tick rate
psr.plotting.animate_rig(rig, corners, heights, profile.t_s, snakemake.output.gif, fps=snakemake.params.fps)
