# The rig's motion files for one profile: checked first; an unsafe profile fails the job
# and writes nothing.
import logging

import psr.plotting
import psr.study
from psr import export, lookup, motion
from psr.inverse import InverseSolver
from psr.rig import rig_from_config

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
rig = rig_from_config(snakemake.params.rig, "config.yaml", top6="reports/top6.csv")
solver = InverseSolver(rig, lookup.load(snakemake.input.table, rig))
profile = motion.read_profile(snakemake.input.profile)
traj, report = export.plan(solver, profile)
logging.info("\n%s", report.text())
if not report.ok:
    raise export.UnsafeProfile(report)
source = snakemake.input.profile
export._atomic_write(snakemake.output.steps, export.steps_text(solver, traj, report, source))
export._atomic_write(snakemake.output.gcode, export.gcode_text(solver, traj, report, source))
replayed = export.replay(solver, snakemake.output.steps, profile)
text = report.text() + (f"\nreplay: max error {replayed['max_error_deg']:.4f} deg, RMS {replayed['rms_error_deg']:.4f} deg,"
                        f" heave {replayed['max_heave_error_m'] * 1e3:.2f} mm\n")
export._atomic_write(snakemake.output.safety, text)
psr.plotting.plot_replay(profile, replayed, snakemake.output.replay)
