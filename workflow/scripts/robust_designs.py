# The robust designs: per table the design whose worst case over the build tolerance is
# largest, the nominal optimum scored the same way, and the top designs by robust score.
import logging

import pandas as pd

import psr.config
import psr.joblog
import psr.refine
import psr.robust
import psr.study

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
study = psr.config.study_from_dict(snakemake.params.study, "the workflow's config")
tolerance = psr.config.tolerance_from_dict(snakemake.params.study, "the workflow's config")
top = psr.refine.ranked(psr.study.read_sweep_tables(list(snakemake.input.tables)), study, study.top)
optimum = pd.read_csv(snakemake.input.optimum)
robust, maps = psr.robust.run_robust(study, tolerance, top, optimum, processes=snakemake.threads)
psr.study.write_csv(robust, snakemake.output.robust)
psr.study.write_csv(maps, snakemake.output.maps)
logging.info("\n%s", robust.to_string(index=False))
