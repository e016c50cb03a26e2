# Fig. 3 analogues: the nominal design with its slider curves, and the sub-optimal
# design l = 1.1, d = 1.15 coloured by yaw, surge and sway, under Eqs. 14 and 15 (the
# constraints of the paper's Section IV).
import psr.config
import psr.joblog
import psr.plotting
from psr import Design
from psr import workspace as ws

psr.joblog.start(snakemake.log, snakemake.rule)  # logging to the log: file, and the error that ends the job
study = psr.config.study_from_dict(snakemake.params.study, "the workflow's config", validated=True)
section_iv = ws.Constraints(eq14=True, eq15=True, eq16=None)
polygon = ws.scoring_polygon(study.polygon)

nominal = ws.sweep(Design(1.0, 1.0), study.grid)
valid = nominal.valid(section_iv)
psr.plotting.plot_workspace_with_slider_curves(nominal, valid, ws.region(nominal, valid), snakemake.output.nominal,
                                               boundary_area_deg2=ws.workspace_areas(nominal, section_iv)[0])

sub = ws.sweep(Design(1.1, 1.15), study.grid)
valid = sub.valid(section_iv)
for quantity in ("yaw", "surge", "sway"):
    psr.plotting.plot_coupling(sub, valid, quantity, getattr(snakemake.output, quantity),
                               polygon if quantity == "yaw" else None)
