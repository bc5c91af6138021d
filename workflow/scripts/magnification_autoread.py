from rtsa.io.tables import write_tsv
from rtsa.magnification.autoread import AutoreadSettings, autoread_study
from rtsa.runlog import logged

p = snakemake.params
with logged(snakemake.log[0]) as log:
    table = autoread_study(
        snakemake.input.sheet,
        p.images_root,
        snakemake.output.annotations,
        AutoreadSettings.from_config(p.cfg),
        observer=p.cfg["auto_observer"],
        spacing_tag=p.cfg["spacing_tag"],
        spacing_fallback=p.cfg["spacing_fallback"],
        device_correction=p.cfg["device_correction"],
    )
    read = table["status"] == "read"
    log.info("%d of %d images read, %.3f s per image on average", read.sum(), len(table), table["seconds"].mean())
    for row in table[~read].itertuples():
        log.info("%s refused: %s", row.image_id, row.reason)
    write_tsv(table, snakemake.output.table)
