"""Stage 4: cohort statistics of the geometry change (thesis 4.7, 5.2)."""
