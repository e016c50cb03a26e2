# Belt forces, motor torques and margins of one profile on the configured rig.
import logging

import psr.joblog
import psr.plotting
from psr import export, files, motion
from psr.inverse import InverseSolver
from psr.config import rig_from_config

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
rig = rig_from_config(snakemake.params.rig, "the workflow's config", top6=next(iter(snakemake.input.top6), None),
                      validated=True)
solver = InverseSolver(rig, psr.joblog.lookup_table(snakemake.input.table, rig))
forces = export.forces(solver, motion.read_profile(snakemake.input.profile))
logging.info("\n%s", forces.summary())
files.atomic_write(snakemake.output.table, forces.table().to_csv(index=False, float_format="%.6g"))
psr.plotting.plot_forces(forces, rig.motor, snakemake.output.figure)
