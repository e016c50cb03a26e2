# Score every platform edge for one arm length (one job per arm length).
import logging

import psr.config
import psr.study

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
study = psr.config.study_from_dict(snakemake.params.study, "the workflow's config")
rows = psr.study.sweep_rows(study, float(snakemake.wildcards.l))
psr.study.write_rows_csv(rows, snakemake.output.table)  # the format of write_csv, without pandas
