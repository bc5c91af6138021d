"""Stage 3: verification of the geometry method by virtual surgery and its sensitivity analyses (thesis 4.2.11-12)."""
