# Tables II and III from the sweep tables.
import logging

import psr.config
import psr.joblog
import psr.study

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
study = psr.config.study_from_dict(snakemake.params.study, "the workflow's config", validated=True)
top, table = psr.study.rank(psr.study.read_sweep_tables(list(snakemake.input.tables)), study)
psr.study.write_csv(table, snakemake.output.study)
psr.study.write_csv(top, snakemake.output.top)
logging.info("\n%s", top.to_string(index=False))
