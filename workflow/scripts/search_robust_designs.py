# The robust search: per table the design whose worst case over the build tolerance is
# largest, and the top designs by robust score (all that does not need reports/optimum.csv).
import logging

import psr.config
import psr.joblog
import psr.refine
import psr.robust
import psr.robust_file
import psr.study

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
study = psr.config.study_from_dict(snakemake.params.study, "the workflow's config", validated=True)
tolerance = psr.config.tolerance_from_dict(snakemake.params.study, "the workflow's config", validated=True)
top = psr.refine.ranked(psr.study.read_sweep_tables(list(snakemake.input.tables)), study, study.top)
search = psr.robust.robust_search(study, tolerance, top, processes=snakemake.threads)
psr.robust_file.write_search(search, snakemake.output.search)
for name, best in search.best.items():
    logging.info("Table %s robust optimum %s: worst %.4f, nominal %.4f", name, best.best, best.worst.area, best.area)
