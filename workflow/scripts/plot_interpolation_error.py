# Accuracy of the paper's three-axis interpolation over the rig's workspace.
import logging

import pandas as pd

import psr.joblog
import psr.plotting
import psr.study
from psr import lookup
from psr.config import rig_from_config

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
rig = rig_from_config(snakemake.params.rig, "the workflow's config", top6=next(iter(snakemake.input.top6), None),
                      validated=True)
table = psr.joblog.lookup_table(snakemake.input.table, rig)
errors = lookup.interpolation_error(table, rig)
psr.plotting.plot_interpolation_error(errors, snakemake.output.figure)
e, near = errors["error_deg"], errors["nearest_deg"]
stats = pd.DataFrame({
    "quantity": ["interpolation_error_deg", "nearest_table_point_deg"],
    "mean": [e.mean(), near.mean()], "p95": [e.quantile(0.95), near.quantile(0.95)], "max": [e.max(), near.max()],
    "samples": [int(e.notna().sum()), len(near)],
})
psr.study.write_csv(stats, snakemake.output.stats)
logging.info("\n%s", stats.to_string(index=False))
