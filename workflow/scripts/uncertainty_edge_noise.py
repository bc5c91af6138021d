from rtsa.magnification import targets as magnification_targets
from rtsa.runlog import logged
from rtsa.uncertainty import edge_scatter, pooled_edge_sd, targets, within_edge_sd

with logged(snakemake.log[0]) as log:
    per_image = magnification_targets.PER_IMAGE.read(snakemake.input.per_image)
    table = edge_scatter(per_image, snakemake.input.annotations,
                         exclude_observers=snakemake.params.exclude_observers,
                         min_points_per_edge=snakemake.params.min_points_per_edge)
    log.info("%d images, %d read by several observers; click SD perpendicular to the edge %.4f mm "
             "(points about their own line: %.4f mm)", len(table), int((table["diameter_dof"] > 0).sum()),
             pooled_edge_sd(table, snakemake.input.per_image), within_edge_sd(table))
    targets.EDGE_NOISE.write(table, snakemake.output[0])
