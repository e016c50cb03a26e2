# The parameter study (paper Section V): one sweep job per arm length, then the ranking.


rule sweep_designs:
    output:
        table="results/sweep/l_{l}.csv",
    params:
        study=sweep_settings(),
    priority: 50
    log:
        "logs/sweep_designs/l_{l}.log",
    benchmark:
        "logs/benchmarks/sweep_designs/l_{l}.tsv"
    threads: 1
    resources:
        mem_mb=sweep_mem_mb,
        runtime=sweep_runtime_min,
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/sweep_designs.py"


rule rank_designs:
    input:
        tables=sweep_tables,
    output:
        top=report("reports/top6.csv", caption="../report/top6.rst", category="Tables"),
        study=report("reports/study.csv", caption="../report/study.rst", category="Tables"),
    params:
        study=ranking_settings(),
    priority: 60
    log:
        "logs/rank_designs.log",
    benchmark:
        "logs/benchmarks/rank_designs.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/rank_designs.py"


rule plot_study:
    input:
        top="reports/top6.csv",
        study="reports/study.csv",
        validation=validation_profiles,
    output:
        area=report("reports/figures/study_area.png", caption="../report/study_area.rst", category="Figures"),
        optimum=report(
            "reports/figures/optimal_workspace.png", caption="../report/optimal_workspace.rst", category="Figures"
        ),
    params:
        study=figure_settings(),
    log:
        "logs/plot_study.log",
    benchmark:
        "logs/benchmarks/plot_study.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/plot_study.py"


rule design_explorer:
    input:
        study="reports/study.csv",
    output:
        page=report("reports/explorer.html", caption="../report/explorer.rst", category="Study"),
    params:
        study=figure_settings(),
    priority: 30
    log:
        "logs/design_explorer.log",
    benchmark:
        "logs/benchmarks/design_explorer.tsv"
    threads: 2  # the outlines, by arm length (psr.explorer)
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/design_explorer.py"
