from rtsa.runlog import logged
from rtsa.surgery import surgery_rows, targets

i, p = snakemake.input, snakemake.params
with logged(snakemake.log[0]) as log:
    rows = surgery_rows(summary_path=i.summary, comparison_rtsa_path=i.comparison_rtsa, safe_zone_path=i.safe_zone,
                        grid_path=i.grid, before_path=i.before, after_path=i.after, body_mass_kg=p.body_mass_kg,
                        published=p.published)
    targets.PUBLISHED.write(rows, snakemake.output[0])
    log.info("%d findings, %d agree", len(rows), int((rows["agrees"] == "yes").sum()))
