# The continuous optimum of Tables II and III, from the grid's best designs.
import logging

import psr.config
import psr.joblog
import psr.refine
import psr.study

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
study = psr.config.study_from_dict(snakemake.params.study, "the workflow's config", validated=True)
settings = psr.config.refine_from_dict(snakemake.params.study, "the workflow's config", validated=True)
table = psr.study.read_sweep_tables(list(snakemake.input.tables))
optimum, path, maps = psr.refine.run_optimum(study, settings, table, processes=snakemake.threads)
psr.study.write_csv(optimum, snakemake.output.optimum)
psr.study.write_csv(path, snakemake.output.path)
psr.study.write_csv(maps, snakemake.output.maps)
logging.info("\n%s", optimum.to_string(index=False))
