"""``DualRotorSeal-v0``: active dampers against seal-induced self-excited vibration."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, SupportsFloat, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from dualrotor_gym.analysis.modal import rpm_to_rad_s
from dualrotor_gym.dynamics.excitation import Unbalance
from dualrotor_gym.dynamics.reduction import NModes
from dualrotor_gym.dynamics.seal import SealParams
from dualrotor_gym.dynamics.seal_params import seal_choices
from dualrotor_gym.envs._info import MUTABLE, copied, sum_terms
from dualrotor_gym.envs._kernels import control as _ekc
from dualrotor_gym.envs._kernels import step as _ek
from dualrotor_gym.envs._modes import lowest_modes, modal_kick
from dualrotor_gym.envs._pickle import env_getstate, env_setstate
from dualrotor_gym.envs._rotor import env_rotor
from dualrotor_gym.envs.params import (
    Value,
    check_env_args,
    check_settings,
    check_value,
    episode_ranges,
    sample,
    substeps,
)
from dualrotor_gym.envs.plant import CONTACT, STATUS, SealPlant
from dualrotor_gym.envs.render import HumanRenderer, render_rgb
from dualrotor_gym.errors import ParameterError
from dualrotor_gym.fe.assembly import RotorSystem

OBS_SCALE = 1e-5  # m: observed displacements are x / OBS_SCALE
REWARD_SCALE = 1e-6  # m: reward terms use (x / REWARD_SCALE)**2
_REWARD_SCALE2 = REWARD_SCALE ** 2
_RESET_KEYS = {"k_s", "mu", "N0", "unbalance_scale", "perturbation"}
_ACTION_DTYPES = (np.dtype(np.float32), np.dtype(np.float64))
_EMPTY = np.zeros(0)  # no noise / velocities / action in the observation (never written)
_apply_action = cast(Callable[..., int], _ekc.apply_action)
_observe_sensors = cast(Callable[..., None], _ekc.observe_sensors)


class DualRotorSealEnv(gym.Env[NDArray[np.float32], NDArray[np.float32]]):
    """Suppress the inter-shaft seal's self-excited vibration with active dampers.

    Description
    -----------
    The default aero-engine dual rotor (``dualrotor_gym/data/default_engine.toml``) turns at
    constant speeds (LP 10,780 rpm, HP 14,000 rpm); the LP and HP shafts touch only through
    the nonlinear friction of the inter-shaft graphite seal, which above a ``mu * k_s``
    threshold makes a forward mode (~59 Hz) grow until contact loss limits it. Active
    dampers at chosen supports push on the shaft there. Each step is one control interval
    (``control_dt``, default 0.5 ms) of coupled rotor-seal dynamics: average-acceleration
    Newmark with ``dt`` substeps (default 1e-4 s, 5 substeps), the seal evaluated exactly
    at each substep (Newton), on the 60-mode reduced model by default (``model="full"``:
    the 244-DOF FE model). The commanded force is held over the interval (zero-order hold)
    or followed by a first-order actuator lag.

    Action Space
    ------------
    ``Box(-1, 1, (2 * len(actuators),), float32)``: ``[Fx, Fy]`` per actuated support, in
    units of ``force_limit`` (N). Out-of-range values are clipped (``info["clipped"]``
    counts them); NaN/inf or a wrong shape raise ValueError.

    Observation Space
    -----------------
    ``Box(float32)``, in this order: ``x, y`` at each sensed support (m / 1e-5, plus
    Gaussian sensor noise of ``sensor_noise`` m), clipped to ``+-obs_bound``; optionally
    (``observe_velocity``) their velocities (m/s / (1e-5 * wL)), same bound; the speeds
    normalised by the operating speeds (in [0, 2]); optionally (``observe_action``) the
    previous action (in [-1, 1]). Seal parameters, growth rates and contact are never
    observed (they are in ``info``).

    Rewards
    -------
    ``r = nonsync + total + effort`` (each term <= 0, all in ``info["reward_terms"]``):
    ``nonsync = -w_nonsync * mean_c (e_c / 1e-6 m)^2`` with ``e_c`` the non-synchronous
    residual of sensor channel ``c``: the true displacement minus its 1x LP and 1x HP
    parts, tracked online by an adaptive notch (LMS) per order at the known spin angles
    (time constant ``track_tau``, s; phasors start from the harmonic response, so there is
    no warm-up); ``total = -w_total * mean_c (x_c / 1e-6 m)^2``;
    ``effort = -w_effort * mean(action^2)``. Both vibration terms use the true
    (noise-free) displacements. On divergence, with no finite state to score, they take
    their value at an amplitude of ``rub_clearance``.

    Starting State
    --------------
    The harmonic unbalance response of the seal-linearised model at t = 0 (Newmark's
    discrete frequency: no transient from it), plus a random perturbation in the lowest 20
    undamped modes (displacement and velocity) whose largest translation is
    ``perturbation`` m (default 1e-7), so that an unstable seal's mode can grow.

    Episode End
    -----------
    Terminated on rub (a sensed support's radial amplitude exceeds ``rub_clearance`` m,
    ``info["rub"]``) or divergence (non-finite state, Newton failure, or a sensed/seal
    translation beyond ``divergence_limit`` m, ``info["diverged"]``; the observation is
    then the last finite one). Truncation: ``max_episode_steps`` of the registration
    (2000 steps = 1 s).

    Arguments
    ---------
    k_s, mu, N0 : float or (low, high), optional
        Seal stiffness (N/m, log-uniform range), friction coefficient, preload (N); sampled
        per episode. Defaults: the split's ranges, else k_s = 5e7 (unstable, ~4 1/s), mu =
        0.3, N0 = 50. ``reset(options={"k_s": ..., ...})`` fixes any for one episode (also
        ``unbalance_scale`` and ``perturbation``).
    split : {"train", "test"}, optional
        Disjoint k_s / mu ranges (see :mod:`dualrotor_gym.envs.params`).
    unbalance_scale : float or (low, high)
        Multiplier of the rotor file's unbalance (-), default 1 (``[[unbalance]]``; none:
        G2.5 on each rotor's heaviest disk, ``dynamics.excitation.system_unbalance``).
    actuators, sensors : sequence of str, optional
        Support names (default: the rotor file's ``[control]``, ``("2#", "3#")`` both for
        the shipped engine; none: the support of each rotor nearest the seal).
    force_limit : float
        Actuator force at action 1, N (default 200).
    actuator_tau : float
        First-order actuator lag time constant, s (0: none).
    control_dt, dt : float
        Control interval (<= 1) and Newmark substep, s (1 to 1000 substeps per interval).
    model : {"reduced", "full"} ; n_modes : int or ModesBelow
        Reduced-order model with ``n_modes`` modes (default 60, or the rotor's DOFs - 2
        when fewer; a ``ModesBelow`` cutoff) or the full FE model.
    sensor_noise : float
        Std of the displacement noise, m (velocities: times wL); drawn from ``np_random``.
    observe_velocity, observe_action : bool
    w_nonsync, w_total, w_effort : float
        Reward weights (>= 0): 1, 0.1, 0.01.
    rub_clearance, divergence_limit : float
        m (defaults 5e-5, 1e-2).
    perturbation : float
        Largest translation of the initial perturbation, m.
    track_tau : float
        Order tracker time constant, s (default 0.02).
    seal_n_uniform : int
        Points of the seal's full-contact quadrature (``SealParams.n_uniform``), default 8:
        exact for the trigonometric terms (degree <= 2) and, for the friction direction,
        an error ~ rho^8 with rho = lateral / spin sliding speed (< 1e-2 below rub here).
    seal_faces, seal_quadrature : str or None
        ``SealParams.faces`` ("right-handed", "left-handed", "two-face"; docs/seal_faces.md)
        and ``.quadrature`` ("fixed", "adaptive"); None: the rotor file's ``[seal]`` value,
        else "right-handed" and "fixed" (the released versions' seal).
    system : RotorSystem, str or Path, optional
        Another rotor model or rotor file (default: the shipped engine); it must mark a
        seal. Its operating point, seal radius, unbalance and supports are used.
    render_mode : None, "rgb_array" or "human"
        An orbit and spectrum figure of the sensed supports (matplotlib,
        :mod:`dualrotor_gym.envs.render`): ``"rgb_array"``: ``render()`` returns it as an
        (H, W, 3) uint8 image (Agg, off-screen); ``"human"``: a pyplot window, redrawn by
        ``reset``, by ``step`` at most ``render_fps`` times per wall second and by every
        ``render()`` (which returns None); ``close()`` closes it. Without an interactive
        matplotlib backend (no display, ``MPLBACKEND=Agg``) ``"human"`` logs a warning
        at construction and draws off-screen (see :mod:`dualrotor_gym.envs.render`).

    Every argument is checked at construction (ParameterError naming it and its range;
    bounds in :mod:`dualrotor_gym.envs.params`).

    Version History
    ---------------
    v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 30}  # noqa: RUF012 (gym.Env's)

    def __init__(self, *, k_s: Value | None = None, mu: Value | None = None,
                 N0: Value = 50.0, split: str | None = None, unbalance_scale: Value = 1.0,
                 actuators: Sequence[str] | None = None, sensors: Sequence[str] | None = None,
                 force_limit: float = 200.0, actuator_tau: float = 0.0,
                 control_dt: float = 5e-4, dt: float = 1e-4, model: str = "reduced",
                 n_modes: NModes | None = None, sensor_noise: float = 0.0,
                 observe_velocity: bool = False, observe_action: bool = False,
                 w_nonsync: float = 1.0, w_total: float = 0.1, w_effort: float = 0.01,
                 rub_clearance: float = 5e-5,
                 divergence_limit: float = 1e-2, perturbation: Value = 1e-7,
                 track_tau: float = 0.02, seal_n_uniform: int = 8,
                 seal_faces: str | None = None, seal_quadrature: str | None = None,
                 render_mode: str | None = None,
                 system: RotorSystem | str | Path | None = None) -> None:
        self.ranges: dict[str, Value] = episode_ranges(split, k_s, mu, N0, unbalance_scale,
                                                       perturbation)
        check_settings(
            positive={"force_limit": force_limit, "control_dt": control_dt, "dt": dt,
                      "rub_clearance": rub_clearance, "track_tau": track_tau,
                      "divergence_limit": divergence_limit},
            nonneg={"actuator_tau": actuator_tau, "sensor_noise": sensor_noise,
                    "w_nonsync": w_nonsync, "w_total": w_total, "w_effort": w_effort})
        check_env_args(n_modes=n_modes, seal_n_uniform=seal_n_uniform, system=system,
                       observe_velocity=observe_velocity, observe_action=observe_action,
                       actuators=actuators, sensors=sensors)
        n_sub = substeps(control_dt, dt)
        if model not in ("reduced", "full"):
            raise ParameterError(f"model must be 'reduced' or 'full', got {model!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ParameterError(f"render_mode must be None or one of "
                                 f"{self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self.seal_n_uniform = int(seal_n_uniform)
        act, sens = self._build_model(system, actuators, sensors, model, n_modes)
        self.seal_faces, self.seal_quadrature = seal_choices(
            seal_faces, seal_quadrature, self.system.spec.seal,
            ("seal_faces", "seal_quadrature"))
        self.control_dt, self.dt = float(control_dt), float(dt)
        self.force_limit, self.actuator_tau = float(force_limit), float(actuator_tau)
        self.sensor_noise = float(sensor_noise)
        self.observe_velocity, self.observe_action = bool(observe_velocity), bool(observe_action)
        self.weights = (float(w_nonsync), float(w_total), float(w_effort))
        self.rub_clearance = float(rub_clearance)
        self._plant_args = (n_sub, act, sens, float(track_tau), float(divergence_limit))
        self._build_plant()
        self._build_spaces(len(act), len(sens))
        self._history: list[NDArray[np.float64]] = []
        self.episode: dict[str, Any] = {}
        self._done = True
        self._viewer: HumanRenderer | None = None
        self._open_viewer()

    # ------------------------------------------------------------------ construction
    def _build_model(self, system: RotorSystem | str | Path | None,
                     actuators: Sequence[str] | None, sensors: Sequence[str] | None,
                     model: str, n_modes: NModes | None) -> tuple[list[int], list[int]]:
        """The rotor model, the actuated and sensed supports, the unbalance, the operating
        speeds and the observation scales (:func:`~dualrotor_gym.envs._rotor.env_rotor`);
        returns the actuator and sensor DOFs."""
        r = env_rotor(system, actuators, sensors, model, n_modes)
        self.system, self.model, sysm = r.system, r.model, r.system
        self.actuators, self.sensors = r.actuators, r.sensors
        #: physical DOFs of the actuator forces and of the sensed displacements
        self.actuator_dofs, self.sensor_dofs = r.actuator_dofs, r.sensor_dofs
        #: seal contact radius, m: the rotor file's [seal] r_s, else DEFAULT_SEAL_RADIUS
        self.seal_radius = r.seal_radius
        #: the unbalance at unbalance_scale 1 (the rotor file's, else derived from it)
        self.unbalance = r.unbalance
        self.w_op = (rpm_to_rad_s(sysm.spec.lp_rpm), rpm_to_rad_s(sysm.spec.hp_rpm))
        #: m per unit of an observed displacement, and m/s per unit of an observed velocity
        #: (observe_velocity): OBS_SCALE * wL
        self.displacement_scale = OBS_SCALE
        self.velocity_scale = OBS_SCALE * self.w_op[0]
        return list(r.actuator_dofs), list(r.sensor_dofs)

    def _build_spaces(self, n_a: int, n_s: int) -> None:
        """The observation and action spaces (see the class docs) and the step buffers."""
        self.obs_bound = float(max(10.0, 1.5 * self.rub_clearance / OBS_SCALE))
        b = self.obs_bound
        lo = [-b] * n_s * (2 if self.observe_velocity else 1) + [0.0, 0.0]
        hi = [b] * n_s * (2 if self.observe_velocity else 1) + [2.0, 2.0]
        if self.observe_action:
            lo += [-1.0] * n_a
            hi += [1.0] * n_a
        self.observation_space = spaces.Box(np.array(lo, np.float32), np.array(hi, np.float32),
                                            dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (n_a,), dtype=np.float32)
        self._act_shape = (n_a,)
        self._obs = np.zeros(len(lo), dtype=np.float32)
        self._speeds = np.array([1.0, 1.0])
        self._prev_action = np.zeros(n_a)

    # ------------------------------------------------------------------ plumbing
    def _build_plant(self) -> None:
        n_sub, act, sens, tau, lim = self._plant_args
        self.plant = SealPlant(self.model, *self.w_op, self.dt, n_sub, act, sens,
                               track_tau=tau, divergence_limit=lim)
        self.plant.lag = 1.0 if self.actuator_tau == 0 else float(
            -np.expm1(-self.dt / self.actuator_tau))

    def _open_viewer(self) -> None:
        if self.render_mode == "human":
            self._viewer = HumanRenderer(self.sensors, self.control_dt,
                                         self.metadata["render_fps"], type(self).__name__)

    def __getstate__(self) -> dict[str, Any]:
        """Pickle everything but the derived matrices (rebuilt on loading) and the window
        (a new one opens on loading): :mod:`dualrotor_gym.envs._pickle`."""
        return env_getstate(self)

    def __setstate__(self, state: dict[str, Any]) -> None:
        env_setstate(self, state)

    # ------------------------------------------------------------------ Gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        super().reset(seed=seed)
        opts = dict(options or {})
        bad = set(opts) - _RESET_KEYS
        if bad:
            raise ParameterError(f"unknown reset option(s) {sorted(bad)}; allowed: "
                                 f"{sorted(_RESET_KEYS)}")
        rng = self.np_random
        val = {k: sample(check_value(k, opts.get(k, r), positive=k in ("k_s", "N0")), rng,
                         log=k == "k_s") for k, r in self.ranges.items()}
        p = self.plant
        r_s = self.seal_radius
        p.set_seal(SealParams(k_s=val["k_s"], N0=val["N0"], mu=val["mu"], r_s=r_s,
                              n_uniform=self.seal_n_uniform, faces=self.seal_faces,
                              quadrature=self.seal_quadrature))
        unb = [Unbalance(u.rotor, u.node, val["unbalance_scale"] * u.magnitude, u.phase)
               for u in self.unbalance]
        p.set_unbalance(unb)
        sigma, f_hz = p.growth_rate()
        q0, v0 = p.steady_state()
        dq, dv = self._perturbation(val["perturbation"], rng)
        self.q0, self.v0 = q0 + dq, v0 + dv
        p.start(self.q0, self.v0)
        self._prev_action[:] = 0.0
        self._history = [p.y.copy()]
        self.t, self._done = 0.0, False
        self._on_start()
        self.episode = {"seal": {"k_s": val["k_s"], "mu": val["mu"], "N0": val["N0"],
                                 "r_s": r_s},
                        "unbalance_scale": val["unbalance_scale"],
                        "perturbation_m": val["perturbation"], "growth_rate": sigma,
                        "growth_frequency_hz": f_hz}
        info = self._info(0, "ok", p.contact())
        if self._viewer is not None:
            self._viewer.update(self._history, force=True)
        return self._observe(), info

    def _on_start(self) -> None:
        """Hook: the plant has started an episode, before the first observation."""

    def _perturbation(self, amp: float, rng: np.random.Generator
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Random displacement and velocity in the lowest 20 undamped modes, scaled so that
        the largest translation of the displacement is ``amp`` m (:mod:`.envs._modes`)."""
        if not hasattr(self, "_modes"):
            self._modes = lowest_modes(self.model, self.system)
        return modal_kick(self._modes, amp, rng, self.system.n_dof)

    def step(self, action: Any) -> tuple[NDArray[np.float32], SupportsFloat, bool, bool,
                                         dict[str, Any]]:
        if self._done:
            raise RuntimeError("call reset() before step() (the episode has ended)")
        a = action  # float32 / float64 arrays as they are (the kernel widens exactly)
        if type(a) is not np.ndarray or a.dtype not in _ACTION_DTYPES:
            a = np.asarray(action, dtype=np.float64)
        if a.shape != self._act_shape:
            raise ValueError(f"action must have shape {self._act_shape}, got {a.shape}")
        p = self.plant
        # clipped into _prev_action, times force_limit into the plant's command
        clipped = _apply_action(a, self.force_limit, self._prev_action, p.u_cmd)
        if clipped < 0:
            raise ValueError(f"action must be finite, got {np.asarray(a, np.float64)}")
        a = self._prev_action
        code = p.advance()
        self.t += self.control_dt
        ok = code == _ek.OK
        terms = self._reward_terms(ok, a)
        if ok:
            amp, c_state = p.stats[2:].tolist()
            rub = amp > self.rub_clearance
            status = "rub" if rub else "ok"
            contact = CONTACT[int(c_state)]
            obs = self._observe()
            if self.render_mode is not None:
                self._history.append(p.y.copy())
        else:  # no finite state to score: the last observation
            status, contact, obs = "diverged", "unknown", self._obs.copy()
        terminated = status != "ok"
        self._done = terminated
        info = self._info(clipped, status, contact, code)
        info["reward_terms"] = terms
        if self._viewer is not None:
            self._viewer.update(self._history, force=terminated)
        return obs, sum_terms(terms), terminated, False, info

    def _reward_terms(self, ok: bool, a: NDArray[np.float64]) -> dict[str, float]:
        """The reward terms of a step (``ok``: it ended with a finite state) with the
        applied action ``a``; the reward is their sum, in this order (see Rewards)."""
        w_ns, w_tot, w_eff = self.weights
        eff = -w_eff * float(a.dot(a)) / a.size  # a.dot: np.dot's BLAS call, less overhead
        if ok:
            ms_res, ms_y, _, _ = self.plant.stats.tolist()
            ns = -w_ns * ms_res / _REWARD_SCALE2
            tot = -w_tot * ms_y / _REWARD_SCALE2
        else:  # no finite state to score: the clearance's worth
            ns = -w_ns * (self.rub_clearance / REWARD_SCALE) ** 2
            tot = -w_tot * (self.rub_clearance / REWARD_SCALE) ** 2
        return {"nonsync": ns, "total": tot, "effort": eff}

    def _observe(self) -> NDArray[np.float32]:
        p = self.plant
        n_s = p.y.size
        noise = self.sensor_noise
        ny = nyd = _EMPTY
        if noise:  # displacements, then velocities
            ny = self.np_random.normal(0.0, noise / OBS_SCALE, n_s)
            if self.observe_velocity:
                nyd = self.np_random.normal(0.0, noise / OBS_SCALE, n_s)
        _observe_sensors(p.y, p.yd if self.observe_velocity else _EMPTY, ny, nyd,
                         1.0 / OBS_SCALE, 1.0 / self.velocity_scale, self.obs_bound,
                         self._speeds, self._prev_action if self.observe_action else _EMPTY,
                         self._obs)
        return self._obs.copy()

    def _info(self, clipped: int, status: str, contact: str, code: int = _ek.OK
              ) -> dict[str, Any]:
        p = self.plant
        info = {"t": self.t, "status": status, "rub": status == "rub",
                "diverged": status == "diverged",
                "message": STATUS.get(code, "") if code != _ek.OK else "",
                "clipped": clipped, "contact": contact,
                "support_displacement_m": p.y.copy(),
                "nonsync_residual_m": p.resid.copy(), "actuator_force_n": p.f_act.copy()}
        for k, v in self.episode.items():  # copies of the mutable entries
            info[k] = copied(v) if isinstance(v, MUTABLE) else v
        return info

    def render(self) -> NDArray[np.uint8] | None:
        """The figure as an image (``"rgb_array"``), or redraw the window (``"human"``:
        returns None); None without a render mode."""
        if self._viewer is not None:
            self._viewer.update(self._history, force=True)
            return None
        if self.render_mode != "rgb_array":
            return None
        return render_rgb(np.array(self._history), self.sensors, self.control_dt)

    def close(self) -> None:
        """Close the ``"human"`` window, if one is open."""
        if self._viewer is not None:
            self._viewer.close()
        super().close()

