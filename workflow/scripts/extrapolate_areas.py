# The slider grid's discretisation error: areas at several grids, Richardson limits.
import logging

import psr.config
import psr.joblog
import psr.refine
import psr.study

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
study = psr.config.study_from_dict(snakemake.params.study, "the workflow's config", validated=True)
settings = psr.config.refine_from_dict(snakemake.params.study, "the workflow's config", validated=True)
conv = psr.refine.run_convergence(study, settings, psr.study.read_sweep_tables(list(snakemake.input.tables)))
psr.study.write_csv(conv, snakemake.output.convergence)
for by in ("rank", "paper_rank"):
    logging.info("separations by %s:\n%s", by, psr.refine.separations(conv, by).to_string(index=False))
