# The rig's high-fidelity lookup table.
import logging
import time

import psr.joblog
from psr import lookup
from psr.config import rig_from_config

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
rig = rig_from_config(snakemake.params.rig, "the workflow's config", top6=next(iter(snakemake.input.top6), None),
                      validated=True)
start = time.perf_counter()
table = lookup.build(rig)
table.save(snakemake.output.table)
logging.info("%d solved points, %d valid, built in %.1f s", len(table.heights), table.valid.sum(),
             time.perf_counter() - start)
