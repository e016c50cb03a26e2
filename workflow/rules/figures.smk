# Figures of one design's workspace (paper Section IV, Fig. 3).


rule plot_workspaces:
    output:
        nominal=report("reports/figures/fig3a_nominal_workspace.png", caption="../report/fig3a.rst", category="Figures"),
        yaw=report("reports/figures/fig3b_yaw_coupling.png", caption="../report/fig3b.rst", category="Figures"),
        surge=report("reports/figures/surge_coupling.png", caption="../report/coupling.rst", category="Figures"),
        sway=report("reports/figures/sway_coupling.png", caption="../report/coupling.rst", category="Figures"),
    params:
        study=workspace_figure_settings(),
    log:
        "logs/plot_workspaces.log",
    benchmark:
        "logs/benchmarks/plot_workspaces.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/plot_workspaces.py"


rule plot_study_force:
    input:
        study="reports/study.csv",
        top="reports/top6.csv",
    output:
        figure=report("reports/figures/study_force.png", caption="../report/study_force.rst", category="Study"),
    log:
        "logs/plot_study_force.log",
    benchmark:
        "logs/benchmarks/plot_study_force.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/plot_study_force.py"
