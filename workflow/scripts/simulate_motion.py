# One motion file run in the MuJoCo twin (docs/twin.md): the run as JSON (psr simulate
# --json's keys) and a figure of tracking and uncommanded motion. A file the twin finds
# unsafe is reported (its "safe": false, the log's warning), not a failed job: the file
# passed psr's own checks, and the report shows both.
import json
import logging

import psr.joblog
import psr.plotting
from psr import files
from psr.config import rig_from_config
from psr.quoting import json_safe
from psr.twin import simulate

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
rig = rig_from_config(snakemake.params.rig, "the workflow's config", top6=next(iter(snakemake.input.top6), None),
                      validated=True)
sim = simulate.simulate(snakemake.input.steps, rig)
failure = sim.failure()
logging.info("%s: %d ticks; against the file's poses %.4f deg, %.3f mm; lost steps %s; %d contacts",
             snakemake.input.steps, len(sim.run.t_s), sim.max_pose_error_deg, sim.max_heave_error_m * 1e3,
             sim.run.lost_steps.tolist(), len(sim.run.contacts))
if failure:
    logging.warning("not safe in the twin: %s", failure)
out = {**sim.as_json(), "file": snakemake.input.steps, "failure": failure}
files.atomic_write(snakemake.output.result, json.dumps(json_safe(out)) + "\n")
psr.plotting.plot_simulation(sim, snakemake.output.figure)
