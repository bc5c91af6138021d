"""Stage 1: radiographic magnification from DICOM and edge annotations (thesis 4.1, 5.1)."""
