# Motion profiles (paper Section VII): one make_profile job per configured profile.


rule make_profile:
    input:
        rig_inputs,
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
    conda:
        "../envs/psr.yaml"
    script:
        "../scripts/make_profile.py"
