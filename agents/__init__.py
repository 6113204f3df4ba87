"""Controllers for the dual-rotor environments (zero, velocity feedback, LQR, LQG, PPO).

Each agent will expose stable-baselines3's
``predict(obs, state=None, episode_start=None, deterministic=False)``. None is implemented
yet: they depend on the environments (see the project's issues).
"""
