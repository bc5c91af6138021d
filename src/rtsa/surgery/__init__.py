"""Stage 6: virtual RTSA and the safe zone of humerus prolongation (thesis 4.6, 5.5-5.6)."""
