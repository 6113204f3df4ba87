"""Native batched ``DualRotorSeal-v0``: ``N`` rotors stepped by one numba call per step.

:class:`DualRotorSealVectorEnv` is what ``gymnasium.make_vec("DualRotorSeal-v0",
num_envs=N, vectorization_mode="vector_entry_point", **kwargs)`` builds. It is the
:class:`~gymnasium.vector.SyncVectorEnv` of ``N`` ``gymnasium.make("DualRotorSeal-v0",
**kwargs)`` (same seeds, same per-env random streams, same infos with ``_key`` masks,
``NEXT_STEP`` autoreset, truncation after ``max_episode_steps``; the same values to
round-off, see below), but the model is built once, the matrices that depend only on the
model and the speeds are shared, and a step is one call of
:func:`dualrotor_gym.envs._kernels.vector.env_step_batch` (or its ``prange`` twin, chosen
per step by measured time unless ``parallel`` says which) over the per-rotor states,
instead of ``N`` Python ``step`` calls. That kernel steps the rotors in lockstep, in blocks
of up to 16 (the default model; :func:`~dualrotor_gym.envs._kernels.vector.block_bounds`),
with each substep's linear part one matrix-matrix product per block (the single env:
matrix-vector products per rotor); the sums run in another order, so observations and
rewards agree with the single env's to round-off (rewards ~1e-12 relative over an episode),
not bit for bit. Serial and parallel kernels agree bit for bit.

Resets (episode start, autoreset) run the single environment's own ``reset`` on a
template :class:`~dualrotor_gym.envs.seal_env.DualRotorSealEnv` with the env's random
generator, then copy the plant's state into the batch: the sampling of the episode
parameters, the harmonic start, the perturbation and the growth rate are the single env's
code. A reset costs ~10 ms (the seal-linearised harmonic response and the eigenvalues
of the 156-state matrix), ~0.5 ms when the seal parameters repeat (the plant remembers
both per parameters: fixed ``k_s``, ``mu``, ``N0``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, cast

import numba
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from dualrotor_gym.envs._info import checked_actions
from dualrotor_gym.envs._kernels import step as _ek
from dualrotor_gym.envs._kernels import vector as _evk
from dualrotor_gym.envs._pickle import PLANT_STATE as _PLANT_STATE
from dualrotor_gym.envs._threads import KernelChoice, select_threading_layer
from dualrotor_gym.envs.plant import CONTACT, STATUS
from dualrotor_gym.envs.seal_env import OBS_SCALE, REWARD_SCALE, DualRotorSealEnv
from dualrotor_gym.errors import ParameterError

_SEAL_KEYS = ("k_s", "mu", "N0", "r_s")
_EPISODE_KEYS = ("unbalance_scale", "perturbation_m", "growth_rate", "growth_frequency_hz")
_STATUS_NAMES = np.array(["ok", "rub", "diverged"], dtype=object)
_CONTACT_NAMES = np.array(CONTACT, dtype=object)
_KERNELS = (cast(Callable[..., None], _evk.env_step_batch),
            cast(Callable[..., None], _evk.env_step_batch_parallel))


class DualRotorSealVectorEnv(VectorEnv):
    """``num_envs`` copies of ``DualRotorSeal-v0`` in batch arrays, one kernel call a step.

    Parameters
    ----------
    num_envs : int
        Number of rotors (sub-environments), >= 1.
    max_episode_steps : int
        Truncation after this many steps of an episode (the registration's 2000 = 1 s at
        the default 2 kHz); ``gymnasium.make_vec`` passes the registered value.
    parallel : bool or None
        None (default): each step runs the serial or the ``prange`` kernel, whichever
        measured faster in the last probe (:class:`~dualrotor_gym.envs._threads.
        KernelChoice`: runs of 8 steps of each at the start, 64 steps later, then every
        500 steps), so the batch uses the idle cores and falls back to one where the
        others are busy; True / False: always the ``prange`` / serial kernel.
        ``numba.set_num_threads`` or ``NUMBA_NUM_THREADS`` set how many threads. The
        results are the same either way, bit for bit (the same blocks of rotors, the same
        arithmetic), so the choice never changes a number.
    threading_layer : {None, "workqueue", "omp", "tbb"}
        numba's threading layer to ask for (None: ``"tbb"`` where it loads, else
        ``"workqueue"``, unless a layer is configured (``NUMBA_THREADING_LAYER``) or already
        running, see :mod:`dualrotor_gym.envs._threads`; nothing with ``parallel=False``,
        which never launches threads). The layer
        is process-wide and fixed by the first parallel launch, so it is set
        (``numba.config.THREADING_LAYER``) only here, at construction, and only if no
        layer is running yet; a different layer already running raises ParameterError.
        ``"tbb"`` and ``"workqueue"`` are fork-safe and avoid the OpenMP layer's launch
        stall on a busy machine.
    device : {"cpu", "torch-cpu", "cuda", "cuda:N"}
        Where the batch steps: ``"cpu"`` (default) the numba kernel; the others the torch
        backend (:mod:`dualrotor_gym.envs._torch`, float64 tensors, the same scheme; needs
        torch, the ``rl`` extra), on the CPU or a CUDA device, for thousands of rotors a
        step beside a policy on the GPU. Its rewards equal the numba kernel's to 1e-9
        relative over an episode (Newton's tolerance; tested on the CPU). Observations,
        rewards and infos come back as NumPy arrays either way.
    **kwargs
        The arguments of :class:`~dualrotor_gym.envs.seal_env.DualRotorSealEnv` (seal
        ranges, actuators, sensors, weights, model, ...), the same for every rotor;
        ``render_mode`` must be None.

    Notes
    -----
    ``step(actions)`` takes ``(num_envs, n_act)`` actions in [-1, 1] (clipped, counted in
    ``info["clipped"]``; NaN/inf or a wrong shape raise ValueError) and returns batched
    observations ``(num_envs, n_obs)`` float32, rewards float64, terminations and
    truncations bool, and an info dict whose entries are arrays over the envs with a
    boolean mask ``info["_key"]`` (nested dicts likewise), as
    :class:`~gymnasium.vector.SyncVectorEnv` builds them. Autoreset mode ``NEXT_STEP``: the
    step after an env's episode ends resets that env (its action is ignored, its reward is
    0, its info is the reset info). ``reset(seed=s)`` seeds env ``i`` with ``s + i``;
    ``options`` go to every env's reset (``options["reset_mask"]``: reset only those).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP,  # noqa: RUF012 (VectorEnv's)
                "render_modes": []}
    #: the single env whose batch this is
    env_class: type[DualRotorSealEnv] = DualRotorSealEnv

    def __init__(self, num_envs: int = 1, *, max_episode_steps: int = 2000,
                 parallel: bool | None = None, threading_layer: str | None = None,
                 device: str = "cpu", **kwargs: Any) -> None:
        if int(num_envs) != num_envs or num_envs < 1:
            raise ParameterError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        if int(max_episode_steps) != max_episode_steps or max_episode_steps < 1:
            raise ParameterError(f"max_episode_steps must be an integer >= 1, got "
                                 f"{max_episode_steps!r}")
        if kwargs.get("render_mode") is not None:
            raise ParameterError("the vector env does not render (render_mode must be None)")
        if parallel is not None and not isinstance(parallel, (bool, np.bool_)):
            raise ParameterError(f"parallel must be None, True or False, got {parallel!r}")
        select_threading_layer(threading_layer, None if parallel is None else bool(parallel))
        if device != "cpu" and device != "torch-cpu" and not str(device).startswith("cuda"):
            raise ParameterError(f"device must be 'cpu', 'torch-cpu' or 'cuda[:N]', "
                                 f"got {device!r}")
        self.device = device
        self._torch: Any = None  # the torch backend (device != "cpu"), on the first step
        self._dirty = np.ones(int(num_envs), dtype=np.bool_)  # reset since the last upload
        self.template = self.env_class(**kwargs)
        t = self.template
        self.num_envs = n = int(num_envs)
        self.max_episode_steps = int(max_episode_steps)
        #: the ``parallel`` argument (None: chosen per step by measured time)
        self.parallel = None if parallel is None else bool(parallel)
        self._choice: KernelChoice | None = None  # on the first step (needs the blocks)
        self._bounds = np.zeros(0, dtype=np.int64)
        self.render_mode = None
        self.single_observation_space = t.observation_space
        self.single_action_space = t.action_space
        self.observation_space = batch_space(t.observation_space, n)
        self.action_space = batch_space(t.action_space, n)
        p = t.plant
        self._state = {k: np.zeros((n, *np.shape(getattr(p, k))), dtype=getattr(p, k).dtype)
                       for k in _PLANT_STATE}
        self._CT: tuple[Any, NDArray[np.float64]] | None = None  # see _linear_operator
        self._stats = np.zeros((n, 4))
        self._kinfo = np.zeros((n, 1))
        self._codes = np.full(n, _ek.OK, dtype=np.int64)
        self._unb_mag = np.zeros((n, 0))  # per-env unbalance m * e, sized on first reset
        self._seal: list[NDArray[Any]] | None = None  # stacked seal args, on first reset
        self._episode = {k: np.zeros(n) for k in (*_SEAL_KEYS, *_EPISODE_KEYS)}
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._obs = np.zeros((n, *(t.observation_space.shape or ())), dtype=np.float32)
        self._t = np.zeros(n)
        self._steps = np.zeros(n, dtype=np.int64)
        self._autoreset = np.zeros(n, dtype=np.bool_)
        self._ready = False

    # ------------------------------------------------------------------ resets
    def _reset_one(self, i: int, seed: int | None, options: dict[str, Any] | None
                   ) -> dict[str, Any]:
        """Reset env ``i`` through the template's ``reset`` with env ``i``'s generator."""
        if seed is not None or self._rngs[i] is None:
            self._rngs[i] = seeding.np_random(seed)[0]
        t = self.template
        t._np_random = self._rngs[i]
        obs, info = t.reset(options=options)
        p = t.plant
        for k in _PLANT_STATE:
            self._state[k][i] = getattr(p, k)
        if self._seal is None:
            self._unb_mag = np.zeros((self.num_envs, p.unb_mag.size))
            self._seal = [np.zeros((self.num_envs, *np.shape(x)), dtype=np.asarray(x).dtype)
                          for x in p.seal_args]
        # the unbalance DOFs (hence the shared Zux, Zuy) are the same in every episode
        self._unb_mag[i] = p.unb_mag
        for arr, x in zip(self._seal, p.seal_args, strict=True):
            arr[i] = x
        for k in _SEAL_KEYS:
            self._episode[k][i] = info["seal"][k]
        for k in _EPISODE_KEYS:
            self._episode[k][i] = info[k]
        self._obs[i] = obs
        self._reset_extra(i)
        self._dirty[i] = True
        self._t[i] = 0.0
        self._steps[i] = 0
        self._autoreset[i] = False
        return info

    def _reset_extra(self, i: int) -> None:
        """Hook: copy env ``i``'s extra per-episode state from the template after its reset
        (nothing in v0)."""

    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict[str, Any] | None = None
              ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset all envs (or those of ``options["reset_mask"]``), seeds as SyncVectorEnv's:
        None (fresh entropy on the first reset, else continue each env's stream), an int
        ``s`` (env ``i`` gets ``s + i``) or a list of ``num_envs`` ints / None."""
        n = self.num_envs
        seeds: list[int | None]
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
        if len(seeds) != n:
            raise ValueError(f"seed list must have num_envs = {n} entries, got {len(seeds)}")
        opts = dict(options) if options is not None else None
        mask = np.ones(n, dtype=np.bool_)
        if opts is not None and "reset_mask" in opts:
            mask = np.asarray(opts.pop("reset_mask"))
            if mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(f"options['reset_mask'] must be a bool array of shape ({n},) "
                                 "with a True entry")
            if not self._ready and not mask.all():
                raise ValueError("the first reset must reset every env")
        infos: dict[str, Any] = {}
        for i in np.flatnonzero(mask):
            infos = self._add_info(infos, self._reset_one(int(i), seeds[i], opts), int(i))
        self._ready = True
        return self._obs.copy(), infos

    # ------------------------------------------------------------------ stepping
    def step(self, actions: Any) -> tuple[NDArray[np.float32], NDArray[np.float64],
                                          NDArray[np.bool_], NDArray[np.bool_],
                                          dict[str, Any]]:
        """One control step of every env (NEXT_STEP autoreset); see the class notes."""
        if not self._ready:
            raise RuntimeError("call reset() before step()")
        t = self.template
        a = checked_actions(actions, cast(tuple[int, ...], self.action_space.shape))
        if -1.0 <= a.min() and a.max() <= 1.0:  # (finite: checked) nothing to clip
            clipped = np.zeros(self.num_envs, dtype=np.intp)
        else:
            clipped = np.count_nonzero(np.abs(a) > 1.0, axis=1)
            a = np.clip(a, -1.0, 1.0)
        resetting = self._autoreset.copy()
        any_reset = bool(resetting.any())
        active = ~resetting
        st = self._state
        if any_reset:
            st["u_cmd"][active] = a[active] * t.force_limit
        else:  # the same products, without the masks
            np.multiply(a, t.force_limit, out=st["u_cmd"])
        p = t.plant
        assert self._seal is not None
        CT = self._linear_operator()
        if self.device != "cpu":
            self._step_torch(active, CT)
        else:
            assert self._choice is not None
            self._choice.run(
                _KERNELS, self._bounds, active, self._codes, CT, p.ZT, p.TsZ, p.dt, p.w[0],
                p.w[1], st["q"], st["v"], st["a"], st["theta"], st["g"], st["jac"],
                st["jpiv"], st["jrate"], p.n_sub, self._unb_mag, p.unb_phase, p.unb_rotor,
                st["f_act"], st["u_cmd"], p.lag, *self._seal, p.newton_tol, p.max_newton,
                p.sens_rows, p.divergence_limit, st["y"], st["yd"], st["ys"], st["z"],
                p.mu_track, st["resid"], self._stats, self._kinfo)
        if any_reset:
            self._t[active] += t.control_dt
            self._steps[active] += 1
        else:
            self._t += t.control_dt
            self._steps += 1
        ok = active & (self._codes == _ek.OK)
        bad = active & ~ok
        stats = self._stats
        ns, tot, eff = self._reward_terms(ok, a)
        rub = ok & (stats[:, 2] > t.rub_clearance)
        self._observe(ok, a)
        rewards = np.where(active, ns + tot + eff, 0.0) if any_reset else ns + tot + eff
        terminated = rub | bad
        truncated = active & (self._steps >= self.max_episode_steps)
        status, contact, message = self._status(rub, bad)
        infos = self._step_info(active, clipped, status, rub, bad, message, contact,
                                ns, tot, eff)
        if any_reset:
            for i in np.flatnonzero(resetting):
                infos = self._add_info(infos, self._reset_one(int(i), None, None), int(i))
        self._autoreset = terminated | truncated
        return self._obs.copy(), rewards, terminated, truncated, infos

    def _status(self, rub: NDArray[np.bool_], bad: NDArray[np.bool_]
                ) -> tuple[NDArray[np.object_], NDArray[np.object_], NDArray[np.object_]]:
        """Per env after a step: ``info["status"]``, the contact state and the kernel's
        message (the single env's); ``rub``, ``bad``: rubbed / diverged (never both)."""
        contact = _CONTACT_NAMES[self._stats[:, 3].astype(np.int64).clip(0, 2)]
        if not (rub.any() or bad.any()):  # every env "ok", no message
            return np.full(self.num_envs, "ok", object), contact, np.full(
                self.num_envs, "", object)
        status = _STATUS_NAMES[rub.astype(np.int64) + 2 * bad]
        contact[bad] = "unknown"
        message = np.array([STATUS.get(int(c), "") if c != _ek.OK else "" for c in
                            self._codes], dtype=object) if bad.any() else np.full(
                                self.num_envs, "", object)
        return status, contact, message

    def _step_torch(self, active: NDArray[np.bool_], CT: NDArray[np.float64]) -> None:
        """The step on the torch backend: copy in the rows reset since the last step, step,
        copy back what the env reads (:data:`dualrotor_gym.envs._torch.batch.OUTPUTS`)."""
        from dualrotor_gym.envs._torch.batch import TorchBatch, resolve_device

        st = self._state
        if self._torch is None:
            self._torch = TorchBatch(resolve_device(self.device), CT, self.template.plant, st)
        if self._dirty.any():
            assert self._seal is not None
            self._torch.upload(np.flatnonzero(self._dirty), st, self._unb_mag, self._seal)
            self._dirty[:] = False
        out = self._torch.step(active, st["u_cmd"])
        for k in ("y", "yd", "ys", "resid", "f_act", "theta"):
            st[k][active] = out[k][active]
        self._stats[active] = out["stats"][active]
        self._kinfo[active] = out["info"][active]
        self._codes[active] = out["codes"][active]

    def _reward_terms(self, ok: NDArray[np.bool_], a: NDArray[np.float64]
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                 NDArray[np.float64]]:
        """``nonsync, total, effort`` of every env (the single env's formulas; the envs
        that did not end ``ok`` are scored at the clearance)."""
        t = self.template
        w_ns, w_tot, w_eff = t.weights
        stats = self._stats
        if ok.all():  # the same values as below, without the selection
            ns = -w_ns * stats[:, 0] / REWARD_SCALE ** 2
            tot = -w_tot * stats[:, 1] / REWARD_SCALE ** 2
        else:
            r_fail = (t.rub_clearance / REWARD_SCALE) ** 2
            ns = np.where(ok, -w_ns * stats[:, 0] / REWARD_SCALE ** 2, -w_ns * r_fail)
            tot = np.where(ok, -w_tot * stats[:, 1] / REWARD_SCALE ** 2, -w_tot * r_fail)
        eff = -w_eff * np.einsum("ij,ij->i", a, a) / a.shape[1]
        return ns, tot, eff

    def _linear_operator(self) -> NDArray[np.float64]:
        """The batched kernel's ``CT`` (:func:`~dualrotor_gym.envs._kernels.vector.
        linear_operator`) for the template plant's matrices now: built on the first step
        after the first reset (which sets the unbalance rows) and again only if the plant's
        unbalance matrices are new ones (``SealPlant.set_unbalance`` keeps them while the
        unbalance DOFs stay the same)."""
        p = self.template.plant
        if self._CT is None or self._CT[0] is not p.ZuxT:
            JiM, JiD, ZuxT, ZuyT, ZaT, _, _, _ = p.kernel_matrices()
            CT = _evk.linear_operator(JiM, JiD, ZuxT, ZuyT, ZaT, p.Ts)
            self._CT = (p.ZuxT, CT)
            tasks = int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
            self._bounds = _evk.block_bounds(self.num_envs, CT.shape[0], CT.shape[1], tasks)
            if self._choice is None:  # one unit of work per block of rotors
                self._choice = KernelChoice.for_batch(self.parallel, self._bounds.size - 1)
        return self._CT[1]

    def _observe(self, ok: NDArray[np.bool_], a: NDArray[np.float64]) -> None:
        """Write the observations of the envs that stepped fine (as the single env's)."""
        t = self.template
        st = self._state
        n_s = st["y"].shape[1]
        b = t.obs_bound
        noise = t.sensor_noise
        rows: slice | NDArray[np.bool_] = slice(None) if ok.all() else ok  # (same rows)
        y = st["y"][rows] * (1.0 / OBS_SCALE)
        yd = st["yd"][rows] * (1.0 / t.velocity_scale) if t.observe_velocity else None
        if noise:  # per env, in the single env's order: displacements, then velocities
            for j, i in enumerate(np.flatnonzero(ok)):
                rng = cast(np.random.Generator, self._rngs[i])
                y[j] += rng.normal(0.0, noise / OBS_SCALE, n_s)
                if yd is not None:
                    yd[j] += rng.normal(0.0, noise / OBS_SCALE, n_s)
        o = self._obs
        o[rows, :n_s] = np.clip(y, -b, b)
        k = n_s
        if yd is not None:
            o[rows, k:k + n_s] = np.clip(yd, -b, b)
            k += n_s
        o[rows, k:k + 2] = t._speeds
        if t.observe_action:
            o[rows, k + 2:] = a[rows]

    def _step_info(self, active: NDArray[np.bool_], clipped: NDArray[np.int64],
                   status: NDArray[Any], rub: NDArray[np.bool_], bad: NDArray[np.bool_],
                   message: NDArray[Any], contact: NDArray[Any], ns: NDArray[np.float64],
                   tot: NDArray[np.float64], eff: NDArray[np.float64]) -> dict[str, Any]:
        """The batched step info of the stepped envs (SyncVectorEnv's layout and dtypes);
        the resetting envs' entries are filled by their reset infos afterwards."""
        m = active.copy()
        ep = self._episode
        if active.all():  # np.where(active, x, 0) is x (a copy)
            def sel(x: NDArray[Any]) -> NDArray[Any]:
                return x.copy()
        else:
            def sel(x: NDArray[Any]) -> NDArray[Any]:
                return np.where(active, x, 0.0 if x.dtype.kind == "f" else 0)
        info: dict[str, Any] = {
            "t": sel(self._t), "status": status, "rub": rub, "diverged": bad,
            "message": message, "clipped": sel(clipped).astype(np.int64),
            "contact": contact, "support_displacement_m": self._state["y"].copy(),
            "nonsync_residual_m": self._state["resid"].copy(),
            "actuator_force_n": self._state["f_act"].copy(),
            "seal": {k: ep[k].copy() for k in _SEAL_KEYS},
            **{k: ep[k].copy() for k in _EPISODE_KEYS},
            "reward_terms": {"nonsync": sel(ns), "total": sel(tot), "effort": sel(eff)}}
        for k in _SEAL_KEYS:
            info["seal"][f"_{k}"] = m.copy()
        for k in ("nonsync", "total", "effort"):
            info["reward_terms"][f"_{k}"] = m.copy()
        if not active.any():  # only resets: SyncVectorEnv has no reward_terms key then
            del info["reward_terms"]
        for k in [k for k in info if not k.startswith("_")]:
            info[f"_{k}"] = m.copy()
        return info

    def close(self, **kwargs: Any) -> None:
        """Nothing to release (no processes, no files)."""
