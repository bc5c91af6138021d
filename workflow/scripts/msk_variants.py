from rtsa.msk import load_geometry, muscle_parameters, solve_variants, targets
from rtsa.runlog import logged

p = snakemake.params
with logged(snakemake.log[0]) as log:
    msk = dict(p.msk)
    settings = dict(msk["variants"])
    sources = {msk["muscle_parameters"]} | {s["value"] for s in settings.values() if s["key"] == "muscle_parameters"}
    tab9 = {s: muscle_parameters(snakemake.input.model, snakemake.input.muscles, s) for s in sorted(sources)}
    geos = {}
    for f in snakemake.input.geometry:
        g = load_geometry(f)
        geos[("anatomical", str(g.frames["trial"].iat[0]))] = g
    pair = tuple(p.pair) if p.pair else None
    if pair:
        geos[pair] = load_geometry(snakemake.input.rtsa[0])
    out = solve_variants(geos, tab9, targets.TAB10.read(snakemake.input.segments), msk=msk, settings=settings, pair=pair)
    targets.VARIANTS.write(out, snakemake.output[0])
    for r in out.itertuples():
        log.info("%s: %.0f N at 90 deg, flexion / abduction %.2f, RTSA flexion %+.1f %% (%.1f s CPU)", r.variant,
                 r.abduction_90_N, r.flexion_over_abduction, r.rtsa_flexion_change_pct, r.cpu_s)
