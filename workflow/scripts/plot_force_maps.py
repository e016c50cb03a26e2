# Static belt forces and the Jacobian's condition over the configured rig's workspace.
import logging

import psr.joblog
import psr.plotting
from psr import dynamics
from psr import workspace as ws
from psr.config import rig_from_config

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
rig = rig_from_config(snakemake.params.rig, "the workflow's config", top6=next(iter(snakemake.input.top6), None),
                      validated=True)
sweep = ws.sweep(rig.design)
fmap = dynamics.force_map(rig.design, rig.r_m, rig.masses, constraints=rig.constraints, sweep=sweep)
logging.info("max static force %.1f N, max force per payload weight %.3f, max condition %.3g",
             fmap.max_force_n, fmap.max_payload_ratio, fmap.max_condition)
region = ws.region(sweep, fmap.valid)
psr.plotting.plot_force_maps(sweep, fmap, snakemake.output.figure, region.geometry)
