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
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/plot_workspaces.py"
