"""Each shoulder's measurement uncertainty: Monte Carlo over perturbed segmentations with
warm-started refits (beyond the thesis; docs/uncertainty.md)."""
