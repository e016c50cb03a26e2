# The design explorer: reports/explorer.html from the study's table (psr/explorer.py computes
# its data, psr/plotting/explorer.py draws and writes the page).
import logging

import psr.config
import psr.explorer
import psr.joblog
import psr.plotting

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
study = psr.config.study_from_dict(snakemake.params.study, "the workflow's config", validated=True)
table = psr.explorer.read_study_table(snakemake.input.study)
data = psr.explorer.explorer_data(study, table, source=snakemake.input.study, log=logging.info,
                                  processes=snakemake.threads)
size = psr.plotting.write_explorer(snakemake.output.page, data, inputs=[snakemake.input.study])
logging.info("%s: %.2f MB", snakemake.output.page, size / 1e6)
