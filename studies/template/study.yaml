# An example study folder (docs/own-study.md): 6 radiographs read by one observer (main), the
# magnification stage only. Written by tools/make_template_study.py (films and clicks from the
# demo generator, made small). Run it from the checkout:
#   .venv/bin/snakemake --cores 2 --directory studies/template
# This file is merged over config/config.yaml: it needs only the keys it changes. Relative paths
# are relative to this folder; results/, logs/ and benchmarks/ are written here too.
data:
  magnification:
    sheet: radiographs.tsv       # images_dir, annotations_dir: the defaults (the sheet's folder, annotations/)
  msk:
    model_dir: ""                # no musculoskeletal model: the joint-load and virtual RTSA stages are not in this study
  # data.geometry left empty: no shoulders, so geometry, verification, cohort statistics (and uncertainty) are not in
  # this study (data.geometry.demo: true would run them on the generated demo instead)
report:
  pdf: false                     # the HTML document only (the PDF needs WeasyPrint's system libraries)
