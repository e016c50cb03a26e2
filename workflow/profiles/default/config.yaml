# The workflow profile. Snakemake picks it up by itself: with no --workflow-profile it
# looks for profiles/default next to the Snakefile and in the working directory, and
# profiles/default at the root is a link to this directory (the Snakefile is at the
# root, the profile lives under workflow/). `--workflow-profile none` runs without it.
cores: 2              # the reference machine has 2 cores; the 41 sweep jobs run two at a time
# The greedy scheduler: Snakemake's default (ilp) solves an integer programme through
# pulp before each batch of jobs: in one run of the main job near idle Snakemake's own
# process took 25.2 CPU s with it, 10.5 with greedy, in the same wall time (2026-12-18,
# docs/speed.md). The rules' priority: (sweep and ranking first, then the longest
# chains) orders the jobs it starts.
scheduler: greedy
show-failed-logs: true  # a failed job's log on the terminal, not only its path
# Each job as one "Finished ... / N of M steps" entry: no rule details (inputs, outputs,
# wildcards: 41 input paths per ranking job), no reasons, no host line. A 4-job study
# prints 43 lines (tests/test_summary.py), 3 more per job; `--workflow-profile none` shows all.
quiet: [rules, reason, host]
# No printshellcmds: every rule runs a script, and "Shell command: None" is noise.
# No default-resources: the rules that declare none (ranking, figures) need little, and an
# entry here would replace the SLURM profile's default-resources (account, partition,
# runtime) whenever both profiles apply.
