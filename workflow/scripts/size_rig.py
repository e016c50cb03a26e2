# One rig sized to one requirement of the config's sizing: section (docs/sizing.md). A
# requirement no rig meets fails the job, naming the constraint and by how much; nothing
# is written then.
import logging
from pathlib import Path

import psr.joblog
from psr import sizing

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
name = snakemake.wildcards.name
cfg = dict(snakemake.params.config)
req = sizing.requirement_from_spec(dict(snakemake.params.spec), cfg["rig"]["tick_hz"], name=name,
                                   where=f"sizing.{name}")
result = sizing.size(cfg, req, top6=snakemake.input.top6, source="config.yaml", robust=snakemake.input.robust)
logging.info("\n%s", sizing.summary(result))
if not result.ok:
    raise sizing.SizingError(f"sizing.{name}: {result.failure_line()}")  # psr.joblog: one line, log and terminal
sizing.write_outputs(result, Path(snakemake.output.config).parent, inputs=list(snakemake.input))
