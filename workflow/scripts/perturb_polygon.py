# Table II under an ensemble of scoring polygons (a stand-in for the paper's Fig. 3b).
import logging

import psr.config
import psr.joblog
import psr.refine
import psr.study

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
study = psr.config.study_from_dict(snakemake.params.study, "the workflow's config", validated=True)
settings = psr.config.refine_from_dict(snakemake.params.study, "the workflow's config", validated=True)
table = psr.study.read_sweep_tables(list(snakemake.input.tables))
sensitivity, vertices = psr.refine.run_sensitivity(study, settings, table)
psr.study.write_csv(sensitivity, snakemake.output.sensitivity)
psr.study.write_csv(vertices, snakemake.output.vertices)
logging.info("\n%s", psr.refine.survivors(sensitivity).to_string(index=False))
logging.info("deepest nominal rank in any member's top 6: %d of %d candidates", psr.refine.deepest_entrant(sensitivity),
             settings.polygon_candidates)
