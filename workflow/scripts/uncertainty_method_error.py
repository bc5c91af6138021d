from rtsa.runlog import logged
from rtsa.uncertainty import method_error_table, sensitivity_method_error, targets
from rtsa.verification import targets as verification_targets

with logged(snakemake.log[0]) as log:
    kind, components = snakemake.params.kind, snakemake.params.components
    if kind == "sensitivity":
        tables = {name: verification_targets.SENS_LONG.read(path)
                  for name, path in zip(snakemake.params.analyses, snakemake.input.sensitivity)}
        table = sensitivity_method_error(tables, components, ", ".join(snakemake.input.sensitivity))
    else:
        path = snakemake.input.get("virtual_surgery") or None
        vs = verification_targets.VIRTUAL_SURGERY.read(path) if path else None
        table = method_error_table(vs, components, kind, path)
    log.info("method error (%s):\n%s", kind, table.to_string())
    targets.METHOD_ERROR.write(table, snakemake.output[0])
