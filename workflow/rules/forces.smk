# Belt forces and motor torques (docs/forces.md): one job per configured profile, and
# the static force maps of the rig's workspace.


rule compute_forces:
    input:
        top6=rig_inputs,
        table="results/lookup_table.npz",
        profile="reports/motion/{name}.profile.csv",
    output:
        table=report("reports/motion/{name}.forces.csv", caption="../report/forces.rst", category="Forces"),
        figure=report("reports/motion/{name}.forces.png", caption="../report/forces.rst", category="Forces"),
    params:
        rig=rig_settings(),
    wildcard_constraints:
        name=profile_names_pattern(),
    log:
        "logs/compute_forces/{name}.log",
    benchmark:
        "logs/benchmarks/compute_forces/{name}.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/compute_forces.py"


rule plot_force_maps:
    input:
        top6=rig_inputs,
    output:
        figure=report("reports/figures/force_maps.png", caption="../report/force_maps.rst", category="Forces"),
    params:
        rig=force_map_settings(),
    log:
        "logs/plot_force_maps.log",
    benchmark:
        "logs/benchmarks/plot_force_maps.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/plot_force_maps.py"
