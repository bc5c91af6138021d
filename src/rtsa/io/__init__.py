"""Files in and out, shared by every stage: result tables and JSON written atomically (and a
folder output staged and renamed into place), the radiographs' DICOM files (pixel spacing,
source-to-detector distance), CT series and meshes (STL), Fiji multi-point CSVs, the study's
sheets (tab-separated, CSV or Excel), and OpenSim's VTP geometry; the results tables'
contracts (:class:`Table`: path, columns and dtypes, read and write). A bad file raises
:class:`rtsa.errors.InputDataError` naming it."""

from rtsa.exports import public

__all__, __getattr__, __dir__ = public(__name__, {
    "tables": ("atomic_path", "read_json", "read_tsv", "staged_folder", "write_json", "write_tsv"),
    "contracts": ("Table", "ContractError", "STR", "INT", "FLOAT", "BOOL", "NUMBER", "BOOL_OR_BLANK", "tables_of"),
    "ct": ("CTVolume", "check_mesh", "load_stl", "read_ct_series", "read_stl", "write_ct_series", "write_stl"),
    "dicom": ("distance_source_to_detector", "open_dicom", "read_radiograph", "write_radiograph"),
    "fiji": ("read_points",),
    "sheets": ("numeric_columns", "read_radiograph_sheet", "read_table"),
    "vtp": ("read_vtp",),
})
