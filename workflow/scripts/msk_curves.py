from rtsa.msk import force_length_curves, targets
from rtsa.runlog import logged

p = snakemake.params
with logged(snakemake.log[0]) as log:
    tab9 = targets.TAB09.read(snakemake.input.muscles)
    c = p.curves
    curves = force_length_curves(tab9, c["muscle"], list(p.models), p.constants, c["l_ce_range"],
                                 c["strain_max"], c["points"])
    targets.CURVES.write(curves, snakemake.output[0])
    log.info("curves of %s for %s", c["muscle"], list(p.models))
