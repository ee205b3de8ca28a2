"""Studies: the paper reproduction, sweeps, optimisation, cross-validation."""
