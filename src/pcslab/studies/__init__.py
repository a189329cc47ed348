"""Studies built on the solver: compression, cells, sweeps, optimisation."""
