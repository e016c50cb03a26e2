# The design that survives its build tolerance (psr/robust.py): per table the design
# whose worst case over the tolerance box is largest, beside the nominal optimum of
# reports/optimum.csv scored the same way. The search reads only the sweep tables, so it
# runs beside refine_designs; robust_designs, the nominal optimum's score, the maps and
# the rows, waits for reports/optimum.csv. Editing tolerance: reruns these and nothing
# upstream of them; editing refine: reruns robust_designs, not the search.


rule search_robust_designs:
    input:
        tables=sweep_tables,
    output:
        search="results/robust/robust_search.json",
    params:
        study=robust_settings(),
    priority: 40
    log:
        "logs/search_robust_designs.log",
    benchmark:
        "logs/benchmarks/search_robust_designs.tsv"
    threads: 2  # Tables II and III side by side, each exactly as alone
    resources:
        runtime=30,
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/search_robust_designs.py"


rule robust_designs:
    input:
        search="results/robust/robust_search.json",
        optimum="reports/optimum.csv",
    output:
        robust=report("reports/robust.csv", caption="../report/robust.rst", category="Beyond the grid"),
        maps="results/robust/robust_maps.csv",
    params:
        study=robust_settings(),
    priority: 40
    log:
        "logs/robust_designs.log",
    benchmark:
        "logs/benchmarks/robust_designs.tsv"
    threads: 2  # the nominal optima and the maps' rows, each exactly as alone
    resources:
        runtime=30,
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/robust_designs.py"


rule plot_robust_designs:
    input:
        robust="reports/robust.csv",
        maps="results/robust/robust_maps.csv",
    output:
        figure=report("reports/figures/robust.png", caption="../report/robust_figure.rst", category="Beyond the grid"),
    params:
        study=robust_figure_settings(),
    log:
        "logs/plot_robust_designs.log",
    benchmark:
        "logs/benchmarks/plot_robust_designs.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/plot_robust_designs.py"
