# One motion profile of the config, fitted to the rig (refused, or scaled where opted in).
import logging

import numpy as np

import psr.joblog
import psr.plotting
from psr import export, motion
from psr import workspace as ws
from psr.inverse import InverseSolver
from psr.config import rig_from_config

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
name, spec = snakemake.wildcards.name, dict(snakemake.params.spec)
rig = rig_from_config(snakemake.params.rig, "the workflow's config", top6=next(iter(snakemake.input.top6), None),
                      validated=True)
solver = InverseSolver(rig, psr.joblog.lookup_table(snakemake.input.table, rig))
profile = motion.profile_from_spec(name, spec, rig)
profile, factor = export.fit_to_rig(solver, profile, scale=spec.get("fit") == "scale")
profile.meta["name"] = name
motion.write_profile(profile, snakemake.output.profile)
logging.info("%s: %d samples, scale factor %.4f", name, len(profile), factor)
if spec["generator"] == "validation":
    s = ws.sweep(rig.design)
    region = ws.region(s, s.valid(rig.constraints))
    psr.plotting.plot_validation_path(region, np.stack([profile.roll_deg, profile.pitch_deg], 1),
                                      snakemake.output.figure, motion.LEVELS)
elif spec["generator"] == "boat":
    sea, hull, _ = motion.boat_sea_and_hull(**{k: v for k, v in spec.items() if k in motion.BOAT_PARAMETERS})
    psr.plotting.plot_boat_profile(profile, sea, hull, snakemake.output.figure, title=f"{name}: boat motion")
else:
    psr.plotting.plot_profile(profile, snakemake.output.figure, title=f"{name}: imported profile")
