# Path generation (paper Section VI): the lookup table of the rig's design and the
# accuracy of the three-axis interpolation.


rule build_lookup_table:
    input:
        top6=rig_inputs,
    output:
        table="results/lookup_table.npz",
    params:
        rig=lookup_table_settings(),
    log:
        "logs/build_lookup_table.log",
    benchmark:
        "logs/benchmarks/build_lookup_table.tsv"
    resources:
        mem_mb=4000,
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/build_lookup_table.py"


rule plot_interpolation_error:
    input:
        top6=rig_inputs,
        table="results/lookup_table.npz",
    output:
        figure=report(
            "reports/figures/interpolation_error.png", caption="../report/interpolation_error.rst", category="Path"
        ),
        stats=report("reports/interpolation_error.csv", caption="../report/interpolation_error.rst", category="Path"),
    params:
        rig=rig_settings(),
    log:
        "logs/plot_interpolation_error.log",
    benchmark:
        "logs/benchmarks/plot_interpolation_error.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/plot_interpolation_error.py"
