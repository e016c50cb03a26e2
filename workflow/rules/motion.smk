# Motion profiles (paper Section VII): one make_profile job per configured profile.


rule make_profile:
    input:
        top6=rig_inputs,
        table="results/lookup_table.npz",
    output:
        profile=report("reports/motion/{name}.profile.csv", caption="../report/profile.rst", category="Motion"),
        figure=report("reports/motion/{name}.png", caption="../report/profile.rst", category="Motion"),
    params:
        rig=rig_settings(),
        spec=profile_spec,
    wildcard_constraints:
        name=profile_names_pattern(),
    log:
        "logs/make_profile/{name}.log",
    benchmark:
        "logs/benchmarks/make_profile/{name}.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/make_profile.py"


rule export_motion:
    input:
        top6=rig_inputs,
        table="results/lookup_table.npz",
        profile="reports/motion/{name}.profile.csv",
    output:
        steps=report("reports/motion/{name}.steps.csv", caption="../report/export.rst", category="Motion"),
        gcode="reports/motion/{name}.gcode",
        safety=report("reports/motion/{name}.safety.txt", caption="../report/export.rst", category="Motion"),
        replay=report("reports/motion/{name}.replay.png", caption="../report/export.rst", category="Motion"),
    params:
        rig=rig_settings(),
    wildcard_constraints:
        name=profile_names_pattern(),
    log:
        "logs/export_motion/{name}.log",
    benchmark:
        "logs/benchmarks/export_motion/{name}.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/export_motion.py"


rule animate_motion:
    input:
        top6=rig_inputs,
        table="results/lookup_table.npz",
        profile="reports/motion/{name}.profile.csv",
    output:
        gif=report("reports/motion/{name}.gif", caption="../report/animation.rst", category="Motion"),
    params:
        rig=rig_settings(),
        fps=config["animation"]["fps"],
    wildcard_constraints:
        name=profile_names_pattern(),
    log:
        "logs/animate_motion/{name}.log",
    benchmark:
        "logs/benchmarks/animate_motion/{name}.tsv"
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/animate_motion.py"
