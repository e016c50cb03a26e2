# Figures of the study beyond its grid: the optimum, the convergence, the polygon ensemble.
import pandas as pd

import psr.config
import psr.joblog
import psr.plotting

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
study = psr.config.study_from_dict(snakemake.params.study, "the workflow's config", validated=True)
maps = pd.read_csv(snakemake.input.maps)
psr.plotting.plot_optimum({t: m for t, m in maps.groupby("table")}, pd.read_csv(snakemake.input.path),
                          pd.read_csv(snakemake.input.optimum), study.arm_lengths, study.platform_edges,
                          snakemake.output.optimum)
psr.plotting.plot_convergence(pd.read_csv(snakemake.input.convergence), snakemake.output.convergence,
                              span_r=study.grid.hi - study.grid.lo)
psr.plotting.plot_polygon_sensitivity(pd.read_csv(snakemake.input.sensitivity), pd.read_csv(snakemake.input.vertices),
                                      snakemake.output.sensitivity)
