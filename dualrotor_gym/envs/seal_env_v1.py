"""``DualRotorSeal-v1``: the seal task posed so that standard RL can learn it."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from dualrotor_gym.envs.params import SPLITS_V1, Value
from dualrotor_gym.envs.rewards import v1_reward_terms
from dualrotor_gym.envs.seal_env import DualRotorSealEnv
from dualrotor_gym.envs.tracking import track_residual, tracker_gain
from dualrotor_gym.errors import ParameterError
from dualrotor_gym.fe.assembly import RotorSystem

#: m: observed residual displacements are e / RESIDUAL_SCALE (velocities: / (.. * wL))
RESIDUAL_SCALE = 1e-6
OBSERVATIONS = ("residual", "raw")
STARTS = ("least_stable", "modes")


class DualRotorSealV1Env(DualRotorSealEnv):
    """Suppress the seal's self-excited vibration with active dampers: the learnable task.

    Description
    -----------
    The plant of ``DualRotorSeal-v0`` (the shipped dual rotor at LP 10,780 / HP 14,000 rpm,
    the inter-shaft seal's nonlinear friction, active dampers at supports 2# and 3#, each
    step one 0.5 ms control interval of 5 Newmark substeps with the seal solved exactly,
    60-mode reduced model), with the task re-posed so that the self-excited vibration, and
    not the unbalance response, is what the agent sees and is scored on (the reasons and
    measurements are in ``docs/v1.md``):

    * the observation is the **non-synchronous residual of the measured signals** (sensor
      noise on by default), so that the seal's mode is not buried under the 3-15x larger
      unbalance response;
    * the reward scores the residual's amplitude on a **log scale** (growth and decay by a
      factor count the same at 1e-8 m and at 1e-5 m); the unbalance response is not scored
      by default;
    * every episode **starts on the least stable mode** of the episode's seal-linearised
      rotor, at an amplitude drawn per episode, so that instability shows within the 1 s
      episode; the splits contain stable and unstable seals alike.

    Action Space
    ------------
    ``Box(-1, 1, (2 * len(actuators),), float32)``: ``[Fx, Fy]`` per actuated support, in
    units of ``force_limit`` N (default 200 N). Clipped (``info["clipped"]``); NaN/inf or a
    wrong shape raise ValueError.

    Observation Space
    -----------------
    ``observation="residual"`` (default): ``Box(-75, 75, (2 n_s [+ n_a],), float32)``: the
    residuals ``e_c`` of the measured support displacements at each sensed support (x, y;
    m / 1e-6), then of their measured velocities (m/s / (1e-6 * wL), wL = 1129 rad/s),
    then optionally (``observe_action``) the previous action. Measured = true + Gaussian
    noise of std ``sensor_noise`` m (velocities: ``sensor_noise * wL`` m/s), drawn from the
    env's ``np_random``. The residual is what a causal order tracker leaves of the
    measurement once its 1x LP and 1x HP parts are removed
    (:mod:`dualrotor_gym.envs.tracking`: an adaptive notch at the encoder's spin angles,
    time constant ``track_tau``), updated once per step; its phasors start from the
    harmonic unbalance response of the linearised model (a tracker that has been running
    before the controller is switched on). ``observation="raw"``: the v0 observation with
    velocities (m / 1e-5, speeds). Values are clipped to the bounds. Seal parameters,
    growth rates, contact and the true state are never observed (they are in ``info``).

    Rewards
    -------
    ``r = nonsync + total + effort`` (:mod:`dualrotor_gym.envs.rewards`; each term in
    ``info["reward_terms"]``), with ``L(ms) = ln(1 + ms/e0^2) / ln(1 + c^2/e0^2)`` in [0, 1]
    (``e0 = reward_floor`` m, ``c = rub_clearance`` m):
    ``nonsync = w_nonsync (1 - L(mean_c e_c^2))`` in [0, w_nonsync], ``e_c`` the *true*
    non-synchronous residual (the plant's own tracker on the noise-free displacements);
    ``total = -w_total L(mean_c x_c^2)`` in [-w_total, 0] (unbalance response; off by
    default); ``effort = -w_effort mean(action^2)`` in [-w_effort, 0]. An episode that rubs
    or diverges forfeits the ``nonsync`` score of the steps it does not play; a diverged
    step scores as at the clearance (``nonsync = 0``, ``total = -w_total``). A controller
    that holds the residual at 1e-8 m earns ~0.96 a step, one that lets it grow to 1e-5 m
    ~0.19.

    Starting State
    --------------
    The harmonic unbalance response of the seal-linearised model at t = 0, plus
    (``start="least_stable"``) the least stable (largest real part) eigenmode of the
    episode's seal-linearised model at a random phase, its largest translation
    ``perturbation`` m (default: log-uniform in [1e-7, 3e-6] m per episode);
    ``start="modes"``: v0's random kick in the lowest 20 undamped modes.

    Episode End
    -----------
    As v0: terminated on rub (a sensed support's radial amplitude beyond ``rub_clearance``)
    or divergence; truncated after ``max_episode_steps`` of the registration (2000 = 1 s).

    Arguments
    ---------
    k_s, mu, N0, split
        As v0, but ``split`` names the v1 splits (:data:`~dualrotor_gym.envs.params.
        SPLITS_V1`: both hold stable and unstable seals); default case k_s = 5e7 N/m,
        mu = 0.3, N0 = 50 N (growth +4.0 1/s).
    observation : {"residual", "raw"}
    start : {"least_stable", "modes"}
    perturbation : float or (low, high)
        Largest translation of the initial perturbation, m (log-uniform when a range).
    sensor_noise : float
        Std of the displacement noise, m (default 1e-8, an eddy-current probe's class).
    w_nonsync, w_total, w_effort : float
        Reward weights (>= 0): 1, 0, 0.05.
    reward_floor : float
        ``e0``, m (default 1e-8): amplitudes below it score (nearly) the full ``w_nonsync``.
    **kwargs
        Every other argument of :class:`~dualrotor_gym.envs.seal_env.DualRotorSealEnv`
        (actuators, sensors, force_limit, actuator_tau, control_dt, dt, model, n_modes,
        observe_action, rub_clearance, divergence_limit, track_tau, seal_n_uniform,
        seal_faces, seal_quadrature, render_mode, system, unbalance_scale), same meaning
        and defaults.

    Version History
    ---------------
    v1: residual observation of the measured signals, log-scale score, least-stable-mode
    start, sensor noise on, new splits (this class). v0: :class:`DualRotorSealEnv`.
    """

    def __init__(self, *, k_s: Value | None = None, mu: Value | None = None,
                 split: str | None = None, observation: str = "residual",
                 start: str = "least_stable", perturbation: Value = (1e-7, 3e-6),
                 sensor_noise: float = 1e-8, w_nonsync: float = 1.0, w_total: float = 0.0,
                 w_effort: float = 0.05, reward_floor: float = 1e-8,
                 actuators: Sequence[str] | None = None, sensors: Sequence[str] | None = None,
                 system: RotorSystem | str | Path | None = None, **kwargs: Any) -> None:
        if split is not None and split not in SPLITS_V1:
            raise ParameterError(f"split must be one of {sorted(SPLITS_V1)} or None, "
                                 f"got {split!r}")
        if observation not in OBSERVATIONS:
            raise ParameterError(f"observation must be one of {OBSERVATIONS}, "
                                 f"got {observation!r}")
        if start not in STARTS:
            raise ParameterError(f"start must be one of {STARTS}, got {start!r}")
        if "observe_velocity" in kwargs:
            raise ParameterError("observe_velocity is not an argument of DualRotorSeal-v1 "
                                 "(both observations include the velocities)")
        rng_k = SPLITS_V1[split].k_s if split else 5e7
        rng_m = SPLITS_V1[split].mu if split else 0.3
        super().__init__(k_s=rng_k if k_s is None else k_s, mu=rng_m if mu is None else mu,
                         perturbation=perturbation, sensor_noise=sensor_noise,
                         observe_velocity=True, w_nonsync=w_nonsync, w_total=w_total,
                         w_effort=w_effort, actuators=actuators, sensors=sensors,
                         system=system, **kwargs)
        if not (np.isfinite(reward_floor) and 0 < reward_floor < self.rub_clearance):
            raise ParameterError(f"reward_floor must be finite and in (0, rub_clearance = "
                                 f"{self.rub_clearance:g}) m, got {reward_floor!r}")
        self.split = split
        self.observation, self.start = observation, start
        self.reward_floor = float(reward_floor)
        n_s, n_a = len(self.sensor_dofs), len(self.actuator_dofs)
        # the measured-signal tracker: channels [y (m), yd (m/s)]
        self._z_meas = np.zeros((1, 2, 2 * n_s, 2))
        self._mu_meas = tracker_gain(self.control_dt, self._plant_args[3])
        self._meas = np.zeros((1, 2 * n_s))
        self._resid_meas = np.zeros((1, 2 * n_s))
        if observation == "residual":
            self.displacement_scale = RESIDUAL_SCALE
            self.velocity_scale = RESIDUAL_SCALE * self.w_op[0]
            self.obs_bound = float(1.5 * self.rub_clearance / RESIDUAL_SCALE)
            b = self.obs_bound
            n_obs = 2 * n_s + (n_a if self.observe_action else 0)
            lo = np.full(n_obs, -b, np.float32)
            hi = np.full(n_obs, b, np.float32)
            lo[2 * n_s:], hi[2 * n_s:] = -1.0, 1.0
            self.observation_space = spaces.Box(lo, hi, dtype=np.float32)
            self._obs = np.zeros(n_obs, dtype=np.float32)

    # ------------------------------------------------------------------ hooks
    def _reward_terms(self, ok: bool, a: NDArray[np.float64]) -> dict[str, float]:
        ms = self.plant.stats[:2] if ok else np.zeros(2)
        terms = v1_reward_terms(np.array([ok]), ms[:1], ms[1:2], a[None, :], self.weights,
                                self.reward_floor, self.rub_clearance)
        return {k: float(v[0]) for k, v in terms.items()}

    def _on_start(self) -> None:
        """Start the measured-signal tracker from the plant's harmonic phasors."""
        p = self.plant
        n_s = p.y.size
        self._z_meas[0, :, :n_s] = p.z
        wn = 2.0 / self.dt * np.tan(0.5 * np.asarray(self.w_op) * self.dt)
        # velocity phasor i wn Z of the displacement phasor Z (Newmark's frequency)
        self._z_meas[0, :, n_s:, 0] = -wn[:, None] * p.z[:, :, 1]
        self._z_meas[0, :, n_s:, 1] = wn[:, None] * p.z[:, :, 0]

    def _observe(self) -> NDArray[np.float32]:
        if self.observation == "raw":
            return super()._observe()
        p = self.plant
        n_s = p.y.size
        m = self._meas
        m[0, :n_s], m[0, n_s:] = p.y, p.yd
        if self.sensor_noise:  # displacements, then velocities (v0's order)
            m[0, :n_s] += self.np_random.normal(0.0, self.sensor_noise, n_s)
            m[0, n_s:] += self.np_random.normal(0.0, self.sensor_noise * self.w_op[0], n_s)
        e = track_residual(m, p.theta[None, :], self._z_meas, self._mu_meas,
                           self._resid_meas)[0]
        o = self._obs
        b = self.obs_bound
        o[:n_s] = np.clip(e[:n_s] / self.displacement_scale, -b, b)
        o[n_s:2 * n_s] = np.clip(e[n_s:] / self.velocity_scale, -b, b)
        if self.observe_action:
            o[2 * n_s:] = self._prev_action
        return o.copy()

    def _perturbation(self, amp: float, rng: np.random.Generator
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        if self.start == "modes":
            return super()._perturbation(amp, rng)
        lam, shape = self.plant.least_stable_mode()
        n = self.system.n_dof
        trans = np.r_[0:n:4, 1:n:4]
        peak = float(np.max(np.abs(shape[trans])))
        z = np.exp(1j * rng.uniform(0.0, 2.0 * np.pi)) * shape * (amp / peak if peak else 0.0)
        return z.real.copy(), (lam * z).real.copy()
