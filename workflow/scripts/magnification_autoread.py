from pathlib import Path

from rtsa.io import staged_folder
from rtsa.magnification import AutoreadSettings, autoread_study, targets
from rtsa.runlog import logged

p = snakemake.params
annotations = Path(snakemake.output.annotations)
with logged(snakemake.log[0]) as log, staged_folder(annotations.parent, [annotations.name]) as tmp:
    table = autoread_study(
        snakemake.input.sheet,
        p.images_root,
        tmp / annotations.name,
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
    targets.AUTOREAD.write(table, snakemake.output.table)
