"""Judging measured samples: reading and validating the samples CSV, the likelihood and exact
grid posterior, the emcee sampler, and the per-sample assessment."""
