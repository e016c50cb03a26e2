# The study beyond its grid (psr/refine.py): the continuous optimum of each table, the
# slider grid's discretisation error and Table II's sensitivity to the scoring polygon.
# Each reads its designs from the sweep tables, so a new ranking.top reruns none of them.


rule refine_designs:
    input:
        tables=sweep_tables,
    output:
        optimum=report("reports/optimum.csv", caption="../report/optimum.rst", category="Beyond the grid"),
        path="results/refine/optimum_path.csv",
        maps="results/refine/objective_maps.csv",
    params:
        study=refine_settings(),
    priority: 40
    log:
        "logs/refine_designs.log",
    benchmark:
        "logs/benchmarks/refine_designs.tsv"
    threads: 2  # every start of both tables, then the maps' meshes, shared by two workers
    resources:
        runtime=30,
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/refine_designs.py"


rule extrapolate_areas:
    input:
        tables=sweep_tables,
    output:
        convergence=report("reports/convergence.csv", caption="../report/convergence.rst", category="Beyond the grid"),
    params:
        study=convergence_settings(),
    priority: 30
    log:
        "logs/extrapolate_areas.log",
    benchmark:
        "logs/benchmarks/extrapolate_areas.tsv"
    threads: 1
    resources:
        runtime=30,
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/extrapolate_areas.py"


rule perturb_polygon:
    input:
        tables=sweep_tables,
    output:
        sensitivity=report(
            "reports/polygon_sensitivity.csv", caption="../report/polygon_sensitivity.rst", category="Beyond the grid"
        ),
        vertices="results/refine/polygon_ensemble.csv",
    params:
        study=sensitivity_settings(),
    priority: 30
    log:
        "logs/perturb_polygon.log",
    benchmark:
        "logs/benchmarks/perturb_polygon.tsv"
    threads: 1
    resources:
        runtime=30,
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/perturb_polygon.py"


rule plot_refinement:
    input:
        optimum="reports/optimum.csv",
        path="results/refine/optimum_path.csv",
        maps="results/refine/objective_maps.csv",
        convergence="reports/convergence.csv",
        sensitivity="reports/polygon_sensitivity.csv",
        vertices="results/refine/polygon_ensemble.csv",
    output:
        optimum=report(
            "reports/figures/optimum.png", caption="../report/optimum_figure.rst", category="Beyond the grid"
        ),
        convergence=report(
            "reports/figures/convergence.png", caption="../report/convergence_figure.rst", category="Beyond the grid"
        ),
        sensitivity=report(
            "reports/figures/polygon_sensitivity.png",
            caption="../report/polygon_sensitivity_figure.rst",
            category="Beyond the grid",
        ),
    params:
        study=refinement_figure_settings(),
    log:
        "logs/plot_refinement.log",
    benchmark:
        "logs/benchmarks/plot_refinement.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/plot_refinement.py"
