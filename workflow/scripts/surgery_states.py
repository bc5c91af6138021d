from rtsa.runlog import logged
from rtsa.surgery import define_states, rtsa_parameters, states_table, targets

cfg = snakemake.params.cfg
with logged(snakemake.log[0]) as log:
    stats = snakemake.input.statistics[0] if snakemake.input.statistics else None
    params, source = rtsa_parameters(cfg["parameters"], stats)
    table = states_table(define_states(cfg, params, source))
    targets.STATES.write(table, snakemake.output[0])
    log.info("RTSA parameters %s (source: %s); %d states", params, source, len(table))
