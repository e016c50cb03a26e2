# The workflow profile: `snakemake --workflow-profile workflow/profiles/default` (what
# `make report` runs). Snakemake looks for profiles/default next to the Snakefile, and
# ours is under workflow/, so it is named on the command line.
cores: 2              # the reference machine has 2 cores; the 41 sweep jobs run two at a time
printshellcmds: true
default-resources:
  mem_mb: 1000        # rules that declare none (ranking, figures) need little
