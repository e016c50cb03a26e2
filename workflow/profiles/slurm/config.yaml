# Run the study on a SLURM cluster (docs/cluster.md):
#   pip install -e '.[cluster]'
#   snakemake --profile workflow/profiles/slurm
executor: slurm          # snakemake-executor-plugin-slurm submits each job with sbatch
jobs: 50                 # jobs queued at once: the 41 sweeps fit in one go
latency-wait: 60         # seconds to wait for outputs to appear on a shared filesystem
retries: 1               # resubmit a job once if it fails (a node lost, a time limit hit)
default-resources:
  # Fill in for your site (sinfo shows partitions; sacctmgr show assoc your accounts):
  # slurm_account: "my-account"
  # slurm_partition: "compute"
  runtime: 10            # minutes, for the rules that declare none (ranking, figures)
  mem_mb: 2000
  # Each sweep job declares its own runtime and mem_mb, sized from the slider grid and
  # the number of platform edges in config.yaml (workflow/rules/common.smk).
# Clusters without job accounting (sacct answers "accounting disabled") need:
# slurm-status-command: squeue
