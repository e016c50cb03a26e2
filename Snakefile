# psr: the 3-PSR design study (Talke et al. 2019) as a Snakemake workflow.
#   snakemake -j2 reports/top6.csv      Tables II and III
#   snakemake -j2                       everything, with the figures
#   snakemake --report reports/report.html
from snakemake.utils import min_version, validate

min_version("8.0")


configfile: "config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/study.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/path.smk"
include: "workflow/rules/motion.smk"
include: "workflow/rules/forces.smk"


report: "workflow/report/workflow.rst"


rule all:
    input:
        "reports/top6.csv",
        "reports/study.csv",
        "reports/figures/study_area.png",
        "reports/figures/optimal_workspace.png",
        rules.plot_workspaces.output,
        "reports/figures/interpolation_error.png",
        profile_targets(),
        export_targets(),
        animation_targets(),
        forces_targets(),
        "reports/figures/force_maps.png",
