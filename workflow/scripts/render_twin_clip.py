# A clip of a boat file's first seconds in the MuJoCo twin, rendered offscreen (only
# requested where rendering works: common.smk's twin_clip_targets).
import logging

import psr.joblog
from psr import motionfile
from psr.config import rig_from_config
from psr.twin import simulate

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
rig = rig_from_config(snakemake.params.rig, "the workflow's config", top6=next(iter(snakemake.input.top6), None),
                      validated=True)
pos = motionfile.read(snakemake.input.steps).pos  # psr's reader; the whole file is simulate_motion's
ticks = min(len(pos), int(round(snakemake.params.seconds * rig.tick_hz)) + 1)
run = simulate.run_positions(rig, pos[:ticks], video=snakemake.output.clip, video_fps=snakemake.params.fps)
if run.video_note:  # the probe said rendering works, but it did not: the job fails, saying why
    raise RuntimeError(run.video_note)
logging.info("%s: %d ticks rendered to %s", snakemake.input.steps, ticks, snakemake.output.clip)
