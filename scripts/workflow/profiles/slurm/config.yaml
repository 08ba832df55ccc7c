# A SLURM cluster: one batch job per point (snakemake-executor-plugin-slurm). Set the partition
# and account of your site; runtime and memory per point are what
# docs/figures.md#fig-6a-on-a-slurm-cluster measures.
# Each run is launched with srun on `ranks` tasks: pass --config ranks=K launcher="srun -n {n}".
executor: slurm
jobs: 100
latency-wait: 60
retries: 1
rerun-incomplete: true
default-resources:
  slurm_partition: "compute"
  slurm_account: ""
  runtime: 720
  mem_mb_per_cpu: 4000
