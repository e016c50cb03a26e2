# The rig's motion files for one profile: checked first; an unsafe profile fails the job
# and writes nothing. Every file is verified by the independent checker before it lands.
import logging

import psr.joblog
import psr.plotting
from psr import export, files, motion, motionfile
from psr.inverse import InverseSolver
from psr.config import rig_from_config

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
rig = rig_from_config(snakemake.params.rig, "the workflow's config", top6=next(iter(snakemake.input.top6), None),
                      validated=True)
solver = InverseSolver(rig, psr.joblog.lookup_table(snakemake.input.table, rig))
profile = motion.read_profile(snakemake.input.profile)
out = {"steps": snakemake.output.steps, "gcode": snakemake.output.gcode}
traj, report = export.export(solver, profile, out, source=snakemake.input.profile, inputs=list(snakemake.input))
logging.info("\n%s", report.text())
replayed = motionfile.replay(snakemake.output.steps, rig, profile)
text = replayed["verification"].report.text() + (
    f"\nreplay: max error {replayed['max_error_deg']:.4f} deg, RMS {replayed['rms_error_deg']:.4f} deg,"
    f" heave {replayed['max_heave_error_m'] * 1e3:.2f} mm\n")
files.atomic_write(snakemake.output.safety, text)
psr.plotting.plot_replay(profile, replayed, snakemake.output.replay)
