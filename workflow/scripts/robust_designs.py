# The robust designs: the robust search's optima and top designs beside the nominal
# optimum of reports/optimum.csv scored the same way, and the maps of the figure.
import logging

import pandas as pd

import psr.config
import psr.joblog
import psr.robust
import psr.robust_file
import psr.study

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
study = psr.config.study_from_dict(snakemake.params.study, "the workflow's config", validated=True)
tolerance = psr.config.tolerance_from_dict(snakemake.params.study, "the workflow's config", validated=True)
search = psr.robust_file.read_search(snakemake.input.search, tolerance)
optimum = pd.read_csv(snakemake.input.optimum)
robust, maps = psr.robust.finish_robust(study, search, optimum, processes=snakemake.threads)
psr.study.write_csv(robust, snakemake.output.robust)
psr.study.write_csv(maps, snakemake.output.maps)
logging.info("\n%s", robust.to_string(index=False))
