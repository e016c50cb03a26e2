# Every design's Table II area against its largest static belt force per unit payload
# weight, the paper's designs marked.
import logging

import pandas as pd

import psr.plotting

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
psr.plotting.plot_study_force(pd.read_csv(snakemake.input.study), pd.read_csv(snakemake.input.top),
                              snakemake.output.figure)
