# Figures of the study: the area over the design grid, and the optimal workspaces (Fig. 4).
import pandas as pd

import psr.config
import psr.joblog
import psr.plotting
import psr.study

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
study = psr.config.study_from_dict(snakemake.params.study, "the workflow's config", validated=True)
table = pd.read_csv(snakemake.input.study)
top = pd.read_csv(snakemake.input.top)
psr.plotting.plot_study_area(table, top, snakemake.output.area)
path = None
if snakemake.input.validation:
    import numpy as np

    from psr.motion import read_profile

    profile = read_profile(snakemake.input.validation[0])
    path = np.stack([profile.roll_deg, profile.pitch_deg], axis=1)
# the legend gives each optimum's score as ranked: top6.csv's area of rank 1 in each table
scores = {r["table"]: float(r["area_deg2"]) for _, r in top[top["rank"] == 1].iterrows()}
psr.plotting.plot_optimal_workspaces(psr.study.optimal_workspaces(study, top), study.polygon, snakemake.output.optimum,
                                     validation_path=path, scores=scores)
