from rtsa.msk import muscle_parameters, segment_parameters, targets
from rtsa.runlog import logged

p = snakemake.params
with logged(snakemake.log[0]) as log:
    tab9 = muscle_parameters(snakemake.input.model, snakemake.input.muscles, p.muscle_source)
    tab10 = segment_parameters(snakemake.input.model, snakemake.input.segments, p.mass_source)
    log.info("%d muscles (%s values), %d bodies (%s masses)", len(tab9), p.muscle_source, len(tab10), p.mass_source)
    targets.TAB09.write(tab9, snakemake.output.muscles)
    targets.TAB10.write(tab10, snakemake.output.segments)
