# Every design's Table II area against its largest static belt force per unit payload
# weight, the paper's designs marked.
import pandas as pd

import psr.joblog
import psr.plotting

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
psr.plotting.plot_study_force(pd.read_csv(snakemake.input.study), pd.read_csv(snakemake.input.top),
                              snakemake.output.figure)
