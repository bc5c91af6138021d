# Snakemake's SLURM executor (snakemake-executor-plugin-slurm, pinned in requirements.txt):
#   snakemake --profile profiles/slurm [targets] [--default-resources slurm_partition=P slurm_account=A]
# Give targets before a list option such as --default-resources (a target after it is taken as
# one more resource). Partition and account belong to your cluster: give them on the command
# line as above or in a profile of your own placed before this one
# (--profile ~/.config/snakemake/mycluster --profile profiles/slurm); without them the
# cluster's default partition is used and the plugin guesses the account from `sacct` (a failed
# guess is only a warning). Every rule declares threads, mem_mb and runtime (docs/cluster.md), so
# no default resources are set here. profiles/default (cores) applies as well.
executor: slurm
# SLURM jobs at a time (queued or running)
jobs: 100
# seconds to wait for an output file to appear on the shared file system after a job ended
latency-wait: 60
# a failed job is submitted again this often (node failures, file-system hiccups)
retries: 2
# small jobs run as one SLURM job each N of their group's connected components: a shoulder's
# geometry and figure; a model state's and trial's muscle geometry and joint loads; figures;
# rows of the safe-zone grid (docs/cluster.md)
group-components:
  - shoulder=4
  - msk=4
  - figures=16
  - grid=4
# poll with squeue: works with and without SLURM accounting (sacct waits forever without
# slurmdbd); squeue shows a finished job for MinJobAge seconds (300 by default)
slurm-status-command: squeue
# first status check this many seconds after a submission (the plugin's default is 40)
slurm-init-seconds-before-status-checks: 10
# one SLURM log per job, kept also when the job succeeded: logs/slurm/<rule or group>/<wildcards>/<jobid>.log
slurm-logdir: logs/slurm
slurm-keep-successful-logs: true
# no --verbose here: it writes each job's whole environment into its SLURM log
