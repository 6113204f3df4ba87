"""``DualRotorSealSpeed-v0``: run the engine up to a commanded operating point."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, SupportsFloat, cast

import numpy as np
import scipy.linalg as sla
from gymnasium import spaces
from numpy.typing import NDArray

from dualrotor_gym.analysis.modal import rpm_to_rad_s
from dualrotor_gym.analysis.stability import stability_vs_speed
from dualrotor_gym.envs._kernels import speed as _sk
from dualrotor_gym.envs._kernels import speed_restart as _sr
from dualrotor_gym.envs._kernels import step as _ek
from dualrotor_gym.envs._rotor import resolve_system
from dualrotor_gym.envs.params import check_value, sample
from dualrotor_gym.envs.plant import SealPlant, _f64
from dualrotor_gym.envs.seal_env import DualRotorSealEnv
from dualrotor_gym.errors import ParameterError

_speed_kernel = _sk.speed_env_step
_restart_kernel = cast(Callable[..., int], _sr.restart_acceleration)
BANDS = ("reduced", "full", "none")
#: where the speed-dependent matrices are formed (see ``speed_matrices``)
SPEED_MATRICES = ("substep", "step")
#: with ``independent_hp`` the HP speed is kept >= this x the LP speed (the seal model is
#: coarse near equal speeds, where its sliding speed vanishes); an env's ``hp_floor``
HP_FLOOR_RATIO = 1.05
#: the shipped engine's operating LP speed, rpm: the speed defaults below are its, scaled
#: by a rotor file's ``lp_rpm / ENGINE_LP_RPM`` (1 for the shipped engine)
ENGINE_LP_RPM = 10780.0


def _rpm(w: float) -> float:
    return float(w) * 30.0 / math.pi


class SpeedPlant(SealPlant):
    """:class:`SealPlant` whose speeds ramp at commanded rates (no Gymnasium here).

    ``self.w`` stays the start speeds (harmonic start, growth rate at the start); the speeds
    now are ``self.speed`` (rad/s) and :meth:`advance` ramps them over one control step at
    ``self.rate`` (rad/s^2). When the rate differs from the previous step's, the
    acceleration state is made consistent with the new rate first (the unbalance's
    tangential force and ``w' G q`` jump with it), as ``simulate()`` does at ``t = 0``.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        m = self.model
        g_lp = m.G["LP"]
        self.mats = (_f64(m.M), _f64(m.C), _f64(m.K), _f64(g_lp),
                     _f64(m.G.get("HP", np.zeros_like(g_lp))))
        lu, piv = sla.lu_factor(m.M)  # M's LU, once: restart_acceleration solves with it
        # in the kernel's layout: the Fortran-order factors' memory and 1-based pivots
        self.M_lu = (np.ascontiguousarray(lu.T), (piv + 1).astype(np.int32))
        self.speed = np.array(self.w, dtype=np.float64)
        self.rate = np.zeros(2)
        self.rate_prev = np.zeros(2)
        #: form the effective matrix once per control step (``speed_matrices="step"``)
        self.per_step = False

    def start(self, q0: NDArray[np.float64], v0: NDArray[np.float64]) -> None:
        super().start(q0, v0)
        self.speed[:] = self.w
        self.rate[:] = 0.0
        self.rate_prev[:] = 0.0

    def restart_acceleration(self) -> None:
        """``a = M^-1 (F - D v - K_eff q)`` at the speeds now and the rates ``self.rate``
        (numba kernel :func:`~dualrotor_gym.envs._kernels.speed_restart.
        restart_acceleration`; its NumPy twin is in tests/naive.py)."""
        _restart_kernel(*self.mats[1:], self.act_rows, self.unb_rows_x, self.unb_rows_y,
                        self.Ts, *self.M_lu, self.speed, self.rate, self.q, self.v, self.a,
                        self.theta, self.f_act, self.unb_mag, self.unb_phase, self.unb_rotor,
                        *self.seal_args)

    def advance(self) -> int:
        """One control step at rates ``self.rate`` with forces ``self.u_cmd``; a status."""
        if not np.array_equal(self.rate, self.rate_prev):
            self.restart_acceleration()
        self.rate_prev[:] = self.rate
        return int(cast(Any, _speed_kernel)(
            *self.mats, self.unb_rows_x, self.unb_rows_y, self.act_rows, self.TsT, self.Ts,
            self.dt,
            self.speed, self.rate, self.q, self.v, self.a, self.theta, self.g, self.n_sub,
            self.per_step,
            self.unb_mag, self.unb_phase, self.unb_rotor, self.f_act, self.u_cmd, self.lag,
            *self.seal_args, self.newton_tol, self.max_newton, self.sens_rows,
            self.divergence_limit, self.y, self.yd, self.ys, self.z, self.mu_track,
            self.resid, self.stats, self.info))


class DualRotorSealSpeedEnv(DualRotorSealEnv):
    """Run the dual rotor from idle to a commanded operating point through its criticals.

    Description
    -----------
    The rotor-seal plant of ``DualRotorSeal-v0`` (same model, seal, unbalance, sensors,
    integrator and reward code), but the speeds are not constant: the agent commands the
    rate of change of the LP speed (and, with ``independent_hp``, of the HP speed; else
    the HP speed follows the operating ratio ``hp_rpm / lp_rpm`` of the rotor file, 1.299
    for the default engine). Each episode starts settled at ``start_rpm`` (LP, default
    2000 rpm) and asks for a target LP speed sampled from ``target_rpm`` (default 9000 to
    10,780 rpm). The direct run-up crosses the unbalance critical speeds of the default
    model (LP 2756, 4113, 8173 rpm; HP 3172, 6479 rpm of HP speed) and, depending on the
    episode's seal parameters, speeds where the seal's self-excited mode grows. Within a
    control interval the speeds ramp linearly at the commanded rates; the dynamics include
    the speed-varying gyroscopic terms ``w G q'`` and ``w' G q`` and the unbalance force
    with angular acceleration, ``Fx = u (w^2 cos th + w' sin th)``, ``Fy = u (w^2 sin th -
    w' cos th)``: the equations of ``simulate()`` (numba kernel
    ``envs/_kernels/speed.py``; at constant rate it equals ``simulate(model,
    SpeedRamp(...), engine="python")``). With ``control_forces`` the dampers of
    ``DualRotorSeal-v0`` act as well. ``info["growth_rate"]`` is the seal-linearised growth
    rate at the start speed, ``info["band"]`` the scan along the path to the target
    (privileged; never observed).

    Action Space
    ------------
    ``Box(-1, 1, (n,), float32)``: the LP speed rate in units of ``lp_rate_limit``
    (rad/s^2), then with ``independent_hp`` the HP rate in units of ``hp_rate_limit``, then
    with ``control_forces`` the damper forces ``[Fx, Fy]`` per actuator in units of
    ``force_limit`` (N). Out-of-range values are clipped (``info["clipped"]`` counts them);
    NaN/inf or a wrong shape raise ValueError. The speeds are clipped to the envelope: a
    rate that would leave it within the interval is reduced so the interval ends on its
    edge (``info["envelope_clipped"]`` counts the rotors so limited, ``info["speed_rate"]``
    gives the applied rates).

    Observation Space
    -----------------
    ``Box(float32)``: the observation of ``DualRotorSeal-v0`` (displacements at the sensed
    supports in m / 1e-5, optionally velocities and the previous damper action, the LP and
    HP speeds normalised by the operating speeds, in [0, 2]), then the target LP speed
    normalised by the operating LP speed (in [0, 2]).

    Rewards
    -------
    ``r = nonsync + total + effort + speed`` (all in ``info["reward_terms"]``): ``nonsync``
    and ``total`` as in ``DualRotorSeal-v0`` (the order tracker follows the varying spin
    angles), ``effort = -w_effort * mean(action^2)`` over the whole action, ``speed =
    -w_speed * ((wL - target) / target)^2`` after the step.

    Starting State
    --------------
    The seal-linearised harmonic unbalance response at ``start_rpm`` (LP) and the ratio's
    HP speed, plus the small random modal perturbation of ``DualRotorSeal-v0``; rates zero.

    Episode End
    -----------
    Terminated on rub or divergence as ``DualRotorSeal-v0``. Truncation:
    ``max_episode_steps`` of the registration (4000 steps = 2 s at 2 kHz; at the default
    rate limit the largest target is reached in 1.5 s).

    Arguments
    ---------
    start_rpm : float
        LP speed at the start, rpm (default 2000).
    target_rpm : float or (low, high)
        Target LP speed, rpm, uniform per episode (default (9000, 10780));
        ``reset(options={"target_rpm": ...})`` fixes one episode's.
    lp_envelope_rpm, hp_envelope_rpm : (low, high)
        Speed envelopes, rpm (defaults: LP (1000, 11500), HP the ratio times LP's); each
        must lie in (0, 2 x the operating speed). The HP speed is also kept >= 1.05 wL
        (the seal's friction needs sliding).
    lp_rate_limit, hp_rate_limit : float
        Rates at action +-1, rad/s^2 (default 600; HP default the ratio times LP's).
        The defaults of these speeds and rates are the shipped engine's; with another
        rotor (``system``) they scale with its operating LP speed (``lp_rpm / 10780``).
    independent_hp : bool
        Command the HP rate too (default False: HP follows the ratio).
    control_forces : bool
        Add the damper-force actions of ``DualRotorSeal-v0`` (default False).
    w_speed : float
        Weight of the speed-tracking term (>= 0), default 10.
    band : {"reduced", "full", "none"}
        Growth rates of the seal-linearised model at ``band_points`` LP speeds from the
        start to the target (ratio HP) into ``info["band"]`` at reset: "reduced" through
        the env's model (ms with the reduced model), "full" through
        ``stability.stability_vs_speed`` on the FE model (about 1 s per speed).
    band_points : int
        Speeds of the band scan (default 9).
    speed_matrices : {"substep", "step"}
        Where the speed-dependent matrices (gyroscopic damping ``wL G_LP + wH G_HP`` and
        ``wL' G_LP + wH' G_HP``) and the Newmark effective matrix are formed: at each
        substep's end speeds, with an LU factorisation per substep ("substep", the
        default, v0-v2), or once per control step at the mean of its substeps' end speeds,
        factorised once ("step", ``DualRotorSealSpeed-v3``'s: ~2.5x cheaper a step, and
        the gyroscopic terms off by at most ``(n_sub - 1) / 2`` substeps of speed change;
        docs/speed_v1.md, "v3"). The unbalance, spin angles and seal use each substep's
        speeds either way.
    **kwargs
        Every argument of ``DualRotorSeal-v0`` (seal ranges, split, unbalance, sensors,
        actuators, force_limit, model, dt, control_dt, reward weights, ...). Note the
        inherited seal default (no ``split``, k_s = 5e7 N/m, mu = 0.3): it is unstable
        along the whole default path (growth ~4.2 1/s at 2000 rpm, ``info["band"]``
        unstable from the start to ~10,000 rpm), so the default task is a run-up through
        self-excitation, not past a band; ``split="train"`` / ``"test"`` sample k_s and
        mu per episode, and the band then varies (it may start at the start speed, or be
        absent). The default is kept for compatibility with ``DualRotorSeal-v0``.

    Version History
    ---------------
    v0: initial version.
    """

    def __init__(self, *, start_rpm: float | None = None,
                 target_rpm: float | tuple[float, float] | None = None,
                 lp_envelope_rpm: tuple[float, float] | None = None,
                 hp_envelope_rpm: tuple[float, float] | None = None,
                 lp_rate_limit: float | None = None, hp_rate_limit: float | None = None,
                 independent_hp: bool = False, control_forces: bool = False,
                 w_speed: float = 10.0, band: str = "reduced", band_points: int = 9,
                 speed_matrices: str = "substep", **kwargs: Any) -> None:
        if speed_matrices not in SPEED_MATRICES:
            raise ParameterError(f"speed_matrices must be one of {SPEED_MATRICES}, got "
                                 f"{speed_matrices!r}")
        self.speed_matrices = speed_matrices  # (before the plant is built)
        kwargs["system"] = resolve_system(kwargs.get("system"))
        # defaults: the shipped engine's, scaled by the rotor's operating LP speed
        s = kwargs["system"].spec.lp_rpm / ENGINE_LP_RPM
        start_rpm = 2000.0 * s if start_rpm is None else start_rpm
        target_rpm = (9000.0 * s, 10780.0 * s) if target_rpm is None else target_rpm
        lp_envelope_rpm = ((1000.0 * s, 11500.0 * s) if lp_envelope_rpm is None
                           else lp_envelope_rpm)
        lp_rate_limit = 600.0 * s if lp_rate_limit is None else lp_rate_limit
        self._start_rpm = float(check_value("start_rpm", start_rpm))  # type: ignore[arg-type]
        super().__init__(**kwargs)
        sysm = self.system
        self.ratio = float(sysm.spec.hp_rpm / sysm.spec.lp_rpm)
        lp_env = check_value("lp_envelope_rpm", tuple(lp_envelope_rpm))
        hp_env = check_value("hp_envelope_rpm", tuple(hp_envelope_rpm) if hp_envelope_rpm
                             else (self.ratio * lp_env[0], self.ratio * lp_env[1]))  # type: ignore[index]
        self.envelope = tuple(tuple(rpm_to_rad_s(x) for x in e)  # type: ignore[union-attr]
                              for e in (lp_env, hp_env))
        for k, (lo, hi) in enumerate(self.envelope):
            if not (0.0 < lo < hi < 2.0 * self.w_op[k]):
                raise ParameterError(f"the {('LP', 'HP')[k]} envelope must satisfy 0 < low < "
                                     "high < 2 x its operating speed")
        self.target_range = check_value("target_rpm", target_rpm)
        for x in np.ravel(self.target_range):
            if not self.envelope[0][0] <= rpm_to_rad_s(float(x)) <= self.envelope[0][1]:
                raise ParameterError(f"target_rpm {x:g} lies outside the LP envelope")
        if not self.envelope[0][0] <= rpm_to_rad_s(self._start_rpm) <= self.envelope[0][1]:
            raise ParameterError("start_rpm lies outside the LP envelope")
        hp_rate = self.ratio * lp_rate_limit if hp_rate_limit is None else hp_rate_limit
        for name, val in (("lp_rate_limit", lp_rate_limit), ("hp_rate_limit", hp_rate)):
            if not (np.isfinite(val) and val > 0):
                raise ParameterError(f"{name} must be finite and > 0, got {val!r}")
        if not (np.isfinite(w_speed) and w_speed >= 0):
            raise ParameterError(f"w_speed must be finite and >= 0, got {w_speed!r}")
        if band not in BANDS:
            raise ParameterError(f"band must be one of {BANDS}, got {band!r}")
        if int(band_points) < 2:
            raise ParameterError(f"band_points must be >= 2, got {band_points!r}")
        self.hp_floor = HP_FLOOR_RATIO
        if independent_hp and self.envelope[1][1] < self.hp_floor * self.envelope[0][1]:
            raise ParameterError(f"with independent_hp the HP envelope's high must be >= "
                                 f"{self.hp_floor:g} x the LP envelope's high (HP is kept >= "
                                 f"{self.hp_floor:g} wL)")
        self.rate_limits = (float(lp_rate_limit), float(hp_rate))
        self.independent_hp, self.control_forces = bool(independent_hp), bool(control_forces)
        self.w_speed = float(w_speed)
        self.band, self.band_points = band, int(band_points)
        self.n_speed = 2 if self.independent_hp else 1
        self._n_force = self._act_shape[0]
        n_act = self.n_speed + (self._n_force if self.control_forces else 0)
        self.action_space = spaces.Box(-1.0, 1.0, (n_act,), dtype=np.float32)
        self._speed_shape = (n_act,)
        base = cast(spaces.Box, self.observation_space)
        self.observation_space = spaces.Box(np.append(base.low, np.float32(0.0)),
                                            np.append(base.high, np.float32(2.0)),
                                            dtype=np.float32)
        self.target = rpm_to_rad_s(float(np.max(self.target_range)))
        self._last_obs = np.zeros(self.observation_space.shape, dtype=np.float32)
        self._extra: dict[str, Any] = {"clipped": 0, "envelope_clipped": 0}

    def _build_plant(self) -> None:
        n_sub, act, sens, tau, lim = self._plant_args
        sysm = self.system
        w0 = rpm_to_rad_s(self._start_rpm)
        self.plant = SpeedPlant(self.model, w0, w0 * sysm.spec.hp_rpm / sysm.spec.lp_rpm,
                                self.dt, n_sub, act, sens, track_tau=tau,
                                divergence_limit=lim)
        self.plant.lag = 1.0 if self.actuator_tau == 0 else float(
            -np.expm1(-self.dt / self.actuator_tau))
        self.plant.per_step = self.speed_matrices == "step"

    def __getstate__(self) -> dict[str, Any]:
        state = super().__getstate__()
        p = cast(SpeedPlant, self.plant)
        state["_speed_state"] = (p.speed.copy(), p.rate.copy(), p.rate_prev.copy())
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        speed, rate, rate_prev = state.pop("_speed_state")
        super().__setstate__(state)
        p = cast(SpeedPlant, self.plant)
        p.speed[:], p.rate[:], p.rate_prev[:] = speed, rate, rate_prev

    # ------------------------------------------------------------------ Gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        opts = dict(options or {})
        target = opts.pop("target_rpm", None)
        self._extra = {"clipped": 0, "envelope_clipped": 0}
        super().reset(seed=seed, options=opts)
        rng_t = self.target_range if target is None else check_value("target_rpm", target)
        t_rpm = sample(rng_t, self.np_random)
        if not self.envelope[0][0] <= rpm_to_rad_s(t_rpm) <= self.envelope[0][1]:
            raise ParameterError(f"target_rpm {t_rpm:g} lies outside the LP envelope")
        self.target = rpm_to_rad_s(t_rpm)
        self.episode["start_rpm"] = self._start_rpm
        self.episode["target_rpm"] = t_rpm
        self.episode["band"] = self._band_scan()
        self._last_obs = self._observe()
        info = self._info(0, "ok", self.plant.contact())
        return self._last_obs.copy(), info

    def _band_scan(self) -> dict[str, Any]:
        """Growth rates of the seal-linearised model from the start to the target speed."""
        if self.band == "none":
            return {}
        p = self.plant
        lps = np.linspace(p.w[0], self.target, self.band_points)
        if self.band == "full":
            st = stability_vs_speed(self.system, lps, p.params, speed_ratio=self.ratio,
                                    n_modes=40)
            g, f = st.growth, st.frequency_hz
        else:
            w_saved, out = p.w, []
            try:
                for wl in lps:
                    p.w = (float(wl), self.ratio * float(wl))
                    out.append(p.growth_rate())
            finally:
                p.w = w_saved
            g, f = np.array([o[0] for o in out]), np.array([o[1] for o in out])
        unstable = lps[g > 0]
        return {"lp_rpm": lps * 30.0 / np.pi, "growth_rate": g, "frequency_hz": f,
                "max_growth_rate": float(np.max(g)),
                "unstable_lp_rpm": ((_rpm(unstable.min()), _rpm(unstable.max()))
                                    if unstable.size else None)}

    def step(self, action: Any) -> tuple[NDArray[np.float32], SupportsFloat, bool, bool,
                                         dict[str, Any]]:
        if self._done:
            raise RuntimeError("call reset() before step() (the episode has ended)")
        a = np.asarray(action, dtype=np.float64)
        if a.shape != self._speed_shape:
            raise ValueError(f"action must have shape {self._speed_shape}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite, got {a}")
        clipped = int(np.count_nonzero(np.abs(a[:self.n_speed]) > 1.0))
        a_speed = np.clip(a[:self.n_speed], -1.0, 1.0)
        p = cast(SpeedPlant, self.plant)
        T = self.control_dt
        w = p.speed
        (lo_l, hi_l), (lo_h, hi_h) = self.envelope
        env_clip = 0
        end_l = float(w[0]) + a_speed[0] * self.rate_limits[0] * T
        end_lc = min(max(end_l, lo_l), hi_l)
        env_clip += end_lc != end_l
        if self.independent_hp:
            end_h = float(w[1]) + a_speed[1] * self.rate_limits[1] * T
            end_hc = min(max(end_h, lo_h, self.hp_floor * end_lc), hi_h)
            env_clip += end_hc != end_h
        else:
            end_hc = self.ratio * end_lc
        rate_l = a_speed[0] * self.rate_limits[0] if end_lc == end_l else (end_lc - w[0]) / T
        if not self.independent_hp:
            rate_h = self.ratio * rate_l
        elif end_hc == end_h:
            rate_h = a_speed[1] * self.rate_limits[1]
        else:
            rate_h = (end_hc - w[1]) / T
        p.rate[:] = (rate_l, rate_h)
        force = a[self.n_speed:] if self.control_forces else np.zeros(self._n_force)
        self._extra = {"clipped": clipped, "envelope_clipped": int(env_clip)}
        obs, _, terminated, truncated, info = super().step(force)
        terms = info["reward_terms"]
        a_all = np.concatenate([a_speed, np.clip(force, -1.0, 1.0)])
        n_eff = a_all.size if self.control_forces else self.n_speed
        terms["effort"] = -self.weights[2] * float(np.dot(a_all, a_all)) / n_eff
        terms["speed"] = -self.w_speed * ((float(p.speed[0]) - self.target) / self.target) ** 2
        if info["diverged"]:
            obs = self._last_obs.copy()
        else:
            self._last_obs = obs
        reward = float(sum(terms.values()))
        return obs, reward, terminated, truncated, info

    def _observe(self) -> NDArray[np.float32]:
        p = cast(SpeedPlant, self.plant)
        self._speeds = p.speed / np.asarray(self.w_op)
        o = super()._observe()
        return np.append(o, np.float32(min(self.target / self.w_op[0], 2.0)))

    def _info(self, clipped: int, status: str, contact: str, code: int = _ek.OK
              ) -> dict[str, Any]:
        info = super()._info(clipped + self._extra["clipped"], status, contact, code)
        p = cast(SpeedPlant, self.plant)
        info["envelope_clipped"] = self._extra["envelope_clipped"]
        info["lp_speed_rpm"], info["hp_speed_rpm"] = _rpm(p.speed[0]), _rpm(p.speed[1])
        info["speed_rate"] = p.rate.copy()
        return info
