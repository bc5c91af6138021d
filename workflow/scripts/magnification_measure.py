from rtsa.magnification import cohort_table, measure_study, targets
from rtsa.runlog import logged

p = snakemake.params
with logged(snakemake.log[0]) as log:
    sheet, per_image, exclusions = measure_study(
        snakemake.input.sheet,
        p.images_root,
        [snakemake.input.annotations, *([snakemake.input.auto_annotations] if "auto_annotations" in snakemake.input.keys() else [])],
        true_diameter_mm=p.true_diameter_mm,
        spacing_tag=p.spacing_tag,
        spacing_fallback=p.spacing_fallback,
        device_correction=p.device_correction,
        min_points_per_edge=p.min_points_per_edge,
        max_edge_angle_deg=p.max_edge_angle_deg,
        plausibility=p.plausibility,
    )
    cohort, exclusions = cohort_table(sheet, per_image, exclusions, p.main_observer, readings=p.readings,
                                      auto_observer=p.auto_observer)
    log.info("%d readings, %d images in the cohort, %d exclusions", len(per_image), len(cohort), len(exclusions))
    targets.PER_IMAGE.write(per_image, snakemake.output.per_image)
    targets.EXCLUSIONS.write(exclusions, snakemake.output.exclusions)
    targets.COHORT.write(cohort, snakemake.output.cohort)
