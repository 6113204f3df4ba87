"""The frequency domain and post-processing: modal analysis, Campbell diagrams, seal
stability, harmonic (unbalance) response, linear state space; spectra, peak labels, orbit
whirl, per-support summaries and waterfalls of simulations.

Layer: imports :mod:`dualrotor_gym.fe`, :mod:`dualrotor_gym.dynamics` and
:mod:`dualrotor_gym.errors`; never the envs or plots.
"""
