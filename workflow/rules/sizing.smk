# Sizing a rig to a requirement (docs/sizing.md): one size_rig job per entry of the
# config's sizing: section (none by default), each writing reports/sizing/<name>/ with
# config.yaml, sizing.md, sizing.png and sizing.json. `snakemake -j2 size` runs them all.


rule size_rig:
    input:
        sizing_sources,
        top6="reports/top6.csv",
        robust="reports/robust.csv",
    output:
        config="reports/sizing/{name}/config.yaml",
        report=report("reports/sizing/{name}/sizing.md", category="Sizing"),
        figure=report("reports/sizing/{name}/sizing.png", category="Sizing"),
        json="reports/sizing/{name}/sizing.json",
    params:
        config=sizing_settings(),
        spec=sizing_spec,
    wildcard_constraints:
        name=sizing_names_pattern(),
    log:
        "logs/size_rig/{name}.log",
    benchmark:
        "logs/benchmarks/size_rig/{name}.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/size_rig.py"


rule size:
    input:
        sizing_targets(),
