from rtsa.figures.geometry import shoulder_complex
from rtsa.io.tables import read_json
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    result = read_json(snakemake.input[0])
    written = shoulder_complex(result, snakemake.params.stem, snakemake.params.style)
    log.info("wrote %s", written)
