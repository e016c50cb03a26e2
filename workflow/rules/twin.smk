# The MuJoCo twin (docs/twin.md): each motion file of reports/motion/ run in a physics
# simulation of the rig, and a clip of each boat file where offscreen rendering works.


rule simulate_motion:
    input:
        top6=rig_inputs,
        steps="reports/motion/{name}.steps.csv",
    output:
        result=report("reports/motion/{name}.sim.json", caption="../report/twin.rst", category="Twin"),
        figure=report("reports/motion/{name}.sim.png", caption="../report/twin.rst", category="Twin"),
    params:
        rig=rig_settings(),
    wildcard_constraints:
        name=profile_names_pattern(),
    log:
        "logs/simulate_motion/{name}.log",
    benchmark:
        "logs/benchmarks/simulate_motion/{name}.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/simulate_motion.py"


rule render_twin_clip:
    input:
        top6=rig_inputs,
        steps="reports/motion/{name}.steps.csv",
    output:
        clip=report("reports/motion/{name}.twin.gif", caption="../report/twin_clip.rst", category="Twin"),
    params:
        rig=rig_settings(),
        seconds=TWIN_CLIP_S,
        fps=config["animation"]["fps"],
    wildcard_constraints:
        name=profile_names_pattern(),
    log:
        "logs/render_twin_clip/{name}.log",
    benchmark:
        "logs/benchmarks/render_twin_clip/{name}.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/render_twin_clip.py"
