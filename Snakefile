# psr: the 3-PSR design study (Talke et al. 2019) as a Snakemake workflow.
#   snakemake -j2 reports/top6.csv      Tables II and III
#   snakemake -j2 reports/explorer.html the design explorer (one HTML page, docs/study.md)
#   snakemake -j2                       everything, with the figures
#   snakemake -j2 reports/convergence.csv  the study beyond its grid (also optimum.csv, polygon_sensitivity.csv)
#   snakemake -j2 reports/robust.csv    the designs that survive their build tolerance (docs/study.md)
#   snakemake -j2 size                  the rigs of the config's sizing: section (docs/sizing.md)
#   snakemake --report reports/report.html
import sys
from pathlib import Path

from snakemake.utils import min_version

import psr.config
import psr.summary

min_version("8.0")


# psr's one config loader reads config.yaml and every --configfile (duplicate keys
# refused), merges them and --config as Snakemake does, and validates the result against
# workflow/schemas/config.schema.yaml and psr's own rules. A bad config ends this
# process here, before any job, with one line naming the file and key. Snakemake's
# settings are read here, so the library never sees Snakemake: config.yaml unless
# Snakemake was told to replace it (or only --configfile files exist), then each
# --configfile, then the --config overrides.
_settings = getattr(workflow, "config_settings", None)
_extra = [Path(p) for p in getattr(_settings, "configfiles", None) or ()]
_replace = bool(getattr(_settings, "replace_workflow_config", False))
_files = ([] if _replace or (_extra and not Path("config.yaml").exists()) else [Path("config.yaml")]) + _extra
try:
    _psr_config = psr.config.load_merged(_files, dict(getattr(_settings, "config", None) or {}))
except psr.config.ConfigError as err:
    sys.exit(f"psr: {err}")
config.clear()
config.update(_psr_config)


include: "workflow/rules/common.smk"
include: "workflow/rules/study.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/path.smk"
include: "workflow/rules/motion.smk"
include: "workflow/rules/forces.smk"
include: "workflow/rules/twin.smk"
include: "workflow/rules/sizing.smk"
include: "workflow/rules/refine.smk"
include: "workflow/rules/robust.smk"


report: "workflow/report/workflow.rst"


# The answer, at the end of every run that made (or found up to date) reports/top6.csv:
# each table's rank 1 against the paper's, the motion files and their safety status,
# the report's path; printed and written to reports/summary.md (psr/summary.py).
onsuccess:
    if psr.summary.in_run(run_outputs()):
        print(psr.summary.write("reports/summary.md"), end="")


rule all:
    input:
        "reports/top6.csv",
        "reports/study.csv",
        "reports/figures/study_area.png",
        "reports/figures/optimal_workspace.png",
        "reports/explorer.html",
        rules.plot_workspaces.output,
        "reports/figures/interpolation_error.png",
        profile_targets(),
        export_targets(),
        animation_targets(),
        forces_targets(),
        simulation_targets(),
        twin_clip_targets(),  # none where MuJoCo cannot render offscreen
        study_force_targets(),
        "reports/figures/force_maps.png",
        sizing_targets(),  # none unless config.yaml has a sizing: section
        "reports/optimum.csv",
        "reports/convergence.csv",
        "reports/polygon_sensitivity.csv",
        rules.plot_refinement.output,
        "reports/robust.csv",
        rules.plot_robust_designs.output,
