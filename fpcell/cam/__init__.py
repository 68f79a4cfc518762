"""CAM (fp-path): part mesh loading and checks, course generators, resampling, task frames."""
