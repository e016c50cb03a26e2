# Score every platform edge for one arm length (one job per arm length).
import psr.config
import psr.joblog
import psr.study

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
study = psr.config.study_from_dict(snakemake.params.study, "the workflow's config", validated=True)
rows = psr.study.sweep_rows(study, float(snakemake.wildcards.l))
psr.study.write_rows_csv(rows, snakemake.output.table)  # the format of write_csv, without pandas
