"""Post-processing of simulations: spectra, peak labels, orbits and whirl."""
