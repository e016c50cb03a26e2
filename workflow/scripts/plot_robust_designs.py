# The robust designs' figure: nominal and robust scores around each table's optima.
import pandas as pd

import psr.config
import psr.joblog
import psr.plotting

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
tolerance = psr.config.tolerance_from_dict(snakemake.params.study, "the workflow's config", validated=True)
psr.plotting.plot_robust(pd.read_csv(snakemake.input.maps), pd.read_csv(snakemake.input.robust),
                         {t: tolerance.half_widths(t) for t in ("II", "III")}, snakemake.output.figure)
