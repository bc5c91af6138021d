from rtsa.demo.geometry import generate
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    paths = generate(snakemake.params.cfg, snakemake.params.seed, snakemake.params.outdir,
                     model_dir=snakemake.params.model_dir, model_file=snakemake.params.model_file)
    log.info("demo geometry cohort written (anatomy %s, projection %s): %s", snakemake.params.cfg["anatomy"],
             snakemake.params.cfg["projection"], paths)
