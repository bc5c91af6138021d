# An example study folder (docs/own-study.md): 6 radiographs read by one observer (main) and 4
# operated shoulders (humerus STL, pre- and postoperative films, Fiji tracings). Written by
# tools/make_template_study.py (from the demo generator, made small; no ground truth). Run it
# from the checkout:
#   .venv/bin/snakemake --cores 2 --directory studies/template
# This file is merged over config/config.yaml: it needs only the keys it changes. Relative paths
# are relative to this folder; results/, logs/ and benchmarks/ are written here too.
data:
  magnification:
    sheet: radiographs.tsv       # images_dir, annotations_dir: the defaults (the sheet's folder, annotations/)
  geometry:
    sheet: shoulders.tsv         # the file columns relative to the sheet's folder; `ct` is an STL per shoulder
  msk:
    model_dir: ""                # no musculoskeletal model: the joint-load and virtual RTSA stages are not in this study
verification:
  n_shoulders: 3                 # the seeded draw of the virtual surgeries: at most the 4 included shoulders
sensitivity:
  n_shoulders: 2
  analyses: []                   # Tab. 3-7 left out here (minutes of refits); e.g. [rotation, nodes] to run them
report:
  pdf: false                     # the HTML document only (the PDF needs WeasyPrint's system libraries)
