"""The markdown report (``results.md``) of a benchmark document written by ``run.py``.

Everything in it is computed from the document: the tables (per case, one row per agent),
the agents that could not be evaluated, and the checks the project promises (issue 5, and
for v1 issue 11): uncontrolled growth in the default unstable case, LQG's non-synchronous
vibration against 0.2x the uncontrolled level, PPO against velocity feedback with the
episodes (seal parameters) where PPO does worse; for v1 also the shipped PPO's bound, the
paired test-split count, the failure rates and the IQM over training seeds.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

UM = 1e6  # m -> um
LQG_TARGET = 0.2  # the bound: LQG non-synchronous RMS <= 0.2x uncontrolled
V1 = "DualRotorSeal-v1"
CASE_TITLES = {"unstable": "Unstable default seal (k_s 5e7 N/m, mu 0.3, N0 50 N)",
               "default": "Default case: unstable seal (k_s 5e7 N/m, mu 0.3, N0 50 N)",
               "train": "split=train (k_s 2e7-4e7 N/m, mu 0.2-0.35)",
               "test": "split=test (k_s 4.5e7-7e7 N/m, mu 0.38-0.5)"}
#: v1's splits (dualrotor_gym.envs.params.SPLITS_V1)
CASE_TITLES_V1 = {**CASE_TITLES,
                  "train": "split=train (k_s 1e7-6e7 N/m, mu 0.15-0.36: stable and unstable)",
                  "test": "split=test (k_s 1e7-7e7 N/m, mu 0.38-0.5: stable and more unstable)"}
#: the bounds of issue 11 that the v1 report checks (measured, never tuned to pass)
PPO_TARGET, SEEDS_TARGET, PAIRED_TARGET = 0.2, 0.3, 18


def _g(v: Any, scale: float = 1.0, fmt: str = ".3g") -> str:
    return "-" if v is None else format(scale * float(v), fmt)


def _ci(m: Mapping[str, Any], scale: float = 1.0) -> str:
    lo, hi = m["ci95"]
    return f"{_g(m['mean'], scale)} [{_g(lo, scale)}, {_g(hi, scale)}]"


def _row(label: str, doc: Mapping[str, Any], zero_ns: float | None, wall: Any) -> str:
    m = doc["metrics"]
    ns = m["nonsync_rms_m"]["mean"]
    ratio = "-" if ns is None or not zero_ns else f"{ns / zero_ns:.3g}"
    return (f"| {label} | {_ci(m['return'])} | {_g(m['return']['iqm'])} | "
            f"{_ci(m['nonsync_rms_m'], UM)} | {ratio} | {_g(m['rms_m']['mean'], UM)} | "
            f"{_g(m['peak_m']['mean'], UM)} | {_g(m['effort']['mean'])} | "
            f"{_ci(m['growth_rate'])} | {_g(doc['failure_rate'], fmt='.2f')} | {wall} |")


HEADER = ("| agent | return: mean [95% CI] | return IQM | non-sync RMS (um): mean [95% CI] "
          "| non-sync vs uncontrolled | RMS (um) | peak (um) | effort (N RMS) "
          "| final growth (1/s): mean [95% CI] | failure rate | wall (s) |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|")


def _cells(doc: Mapping[str, Any], case: str) -> dict[str, Mapping[str, Any]]:
    return {c["agent"]: c for c in doc["cells"] if c["case"] == case}


def _nonsync(c: Mapping[str, Any] | None) -> float | None:
    if not c or not c["ok"]:
        return None
    v = c["result"]["metrics"]["nonsync_rms_m"]["mean"]
    return None if v is None else float(v)


def _case_table(doc: Mapping[str, Any], case: str) -> list[str]:
    cells = _cells(doc, case)
    zero_ns = _nonsync(cells.get("zero"))
    titles = CASE_TITLES_V1 if doc["env"] == V1 else CASE_TITLES
    lines = [f"### {titles.get(case, case)}", "", HEADER]
    for name, c in cells.items():
        if not c["ok"]:
            continue
        label = name + (" (privileged: true state)" if name in doc["privileged"] else "")
        label += " (shipped policy)" if name == "ppo" else ""
        lines.append(_row(label, c["result"], zero_ns, c["wall_s"]))
    seeds = doc.get("ppo_seeds", {}).get("cases", {}).get(case)
    if seeds and seeds["aggregate"]:
        agg = seeds["aggregate"]
        wall = round(sum(c["wall_s"] for c in seeds["cells"]), 1)
        lines.append(_row(f"ppo, {agg['n_seeds']} training seeds (mean over seeds, CI over "
                          "seeds)", agg, zero_ns, wall))
    bad = {n: c["error"] for n, c in cells.items() if not c["ok"]}
    if bad:
        lines += ["", "Not evaluated: " + "; ".join(
            f"`{n}` ({'missing' if cells[n].get('missing') else 'error'}: {e[:160]})"
            for n, e in bad.items())]
    return [*lines, ""]


def _checks(doc: Mapping[str, Any]) -> list[str]:
    out = ["## Checks (issue 11)" if doc["env"] == V1 else "## Checks (issue 5)", ""]
    first = next(iter(doc["cases"]))
    un = _cells(doc, first)
    z = un.get("zero")
    if z and z["ok"]:
        r = z["result"]
        st = r["per_episode"]["status"]
        out.append(f"- Uncontrolled, unstable case: final growth rate "
                   f"{_ci(r['metrics']['growth_rate'])} 1/s (seal-linearised: "
                   f"{_g(r['per_episode']['linear_growth_rate'][0])} 1/s); "
                   f"{st.count('rub')} of {len(st)} episodes rub, "
                   f"{st.count('diverged')} diverge within "
                   f"{max(r['per_episode']['steps'])} steps.")
    fig = doc.get("figure", {}).get("episodes", {})
    if fig:
        out.append(f"- Longer episode of the figure ({doc['figure']['seconds']:g} s, unstable "
                   "case): " + "; ".join(
                       f"{n}: {e['status']} at {e['t_end_s']:.2f} s, non-synchronous RMS "
                       f"of the last 0.5 s {_g(e['nonsync_rms_last_0.5s_m'], UM)} um, peak "
                       f"{_g(e['peak_m'], UM)} um" for n, e in fig.items()) + ".")
    for case in doc["cases"]:
        cells = _cells(doc, case)
        zn, ln = _nonsync(cells.get("zero")), _nonsync(cells.get("lqg"))
        if zn and ln is not None:
            ok = "met" if ln <= LQG_TARGET * zn else "NOT met"
            lin = cells["zero"]["result"]["per_episode"]["linear_growth_rate"]
            n_un = sum(1 for g in lin if g is not None and g > 0)
            out.append(f"- {case}: LQG non-synchronous RMS = {ln / zn:.3g}x uncontrolled "
                       f"(target <= {LQG_TARGET}x): {ok} ({n_un} of {len(lin)} episodes "
                       "linearly unstable uncontrolled; in a stable one the uncontrolled "
                       "residual is the decaying initial perturbation).")
        out += _ppo_vs_velocity(case, cells)
    if doc["env"] == V1:
        out += _v1_checks(doc)
    return [*out, ""]


def _v1_checks(doc: Mapping[str, Any]) -> list[str]:
    """The done-when bounds of issue 11, each stated as met or NOT met."""
    out = []
    first = next(iter(doc["cases"]))
    cells = _cells(doc, first)
    zn, p = _nonsync(cells.get("zero")), cells.get("ppo")
    if zn and p and p["ok"]:
        m = p["result"]["metrics"]
        ratio, g = m["nonsync_rms_m"]["mean"] / zn, m["growth_rate"]["mean"]
        ok = "met" if ratio <= PPO_TARGET and g < 0 else "NOT met"
        out.append(f"- Shipped PPO, {first} case: non-synchronous RMS {ratio:.3g}x "
                   f"uncontrolled (target <= {PPO_TARGET}x), final growth {g:.3g} 1/s "
                   f"(target < 0): {ok}.")
    t = _cells(doc, "test")
    p, v, lq = t.get("ppo"), t.get("velocity"), t.get("lqg")
    if p and v and p["ok"] and v["ok"]:
        pe, ve = p["result"]["per_episode"], v["result"]["per_episode"]
        n = len(pe["return"])
        by_ret = sum(1 for a, b in zip(pe["return"], ve["return"], strict=True)
                     if a is not None and b is not None and a > b)
        by_ns = sum(1 for a, b in zip(pe["nonsync_rms_m"], ve["nonsync_rms_m"], strict=True)
                    if a is not None and b is not None and a < b)
        ok = "met" if by_ret >= PAIRED_TARGET * n / 20 else "NOT met"
        out.append(f"- Test split, PPO vs velocity feedback: higher return in {by_ret} of {n} "
                   f"paired episodes (target >= {PAIRED_TARGET} of 20): {ok}; lower "
                   f"non-synchronous RMS in {by_ns} of {n}.")
        if lq and lq["ok"]:
            pf, lf = p["result"]["failure_rate"], lq["result"]["failure_rate"]
            out.append(f"- Test split failure rate: PPO {pf:.2f}, LQG {lf:.2f} (target: PPO "
                       f"no worse): {'met' if pf <= lf else 'NOT met'}.")
    seeds = doc.get("ppo_seeds", {}).get("cases", {}).get(first, {}).get("aggregate", {})
    r = seeds.get("nonsync_ratio_to_zero")
    if r and "iqm" in r:
        tr = doc["ppo_seeds"]["training"]
        walls = [v["wall_s"] for v in tr["seeds"].values() if "wall_s" in v]
        ok = "met" if r["iqm"] <= SEEDS_TARGET else "NOT met"
        out.append(f"- PPO from scratch, {seeds['n_seeds']} seeds x "
                   f"{tr['config']['total_timesteps']} env steps at the tuned defaults, "
                   f"{first} case: IQM of the non-synchronous ratio to uncontrolled "
                   f"{r['iqm']:.3g} [95% CI {r['ci95'][0]:.3g}, {r['ci95'][1]:.3g}] "
                   f"({r['method']}; per seed "
                   f"{', '.join(f'{x:.3g}' for x in r['per_seed'])}; target <= "
                   f"{SEEDS_TARGET}x): {ok}. Training wall time per seed: "
                   f"{', '.join(f'{w:.0f} s' for w in walls) or 'reused runs'}.")
    elif r:
        out.append(f"- PPO seeds' IQM: not computed ({r['error']}).")
    return out


def _ppo_vs_velocity(case: str, cells: Mapping[str, Mapping[str, Any]]) -> list[str]:
    p, v = cells.get("ppo"), cells.get("velocity")
    if not (p and v and p["ok"] and v["ok"]):
        return []
    pr, vr = p["result"], v["result"]
    pn, vn = pr["metrics"]["nonsync_rms_m"]["mean"], vr["metrics"]["nonsync_rms_m"]["mean"]
    pret, vret = pr["metrics"]["return"]["mean"], vr["metrics"]["return"]["mean"]
    verdict = "matches or beats" if pret >= vret else "falls behind"
    line = (f"- {case}: PPO (shipped) {verdict} velocity feedback on mean return "
            f"({pret:.4g} vs {vret:.4g}); non-synchronous RMS {pn * UM:.3g} vs "
            f"{vn * UM:.3g} um.")
    pe, ve = pr["per_episode"], vr["per_episode"]
    worse = [i for i in range(len(pe["return"]))
             if pe["return"][i] is not None and ve["return"][i] is not None
             and pe["return"][i] < ve["return"][i]]
    if worse:
        line += (f" PPO's return is lower in {len(worse)} of {len(pe['return'])} paired "
                 f"episodes, {_where(pe, worse)}")
        better = [i for i in range(len(pe["return"])) if i not in worse]
        line += (f"; at least velocity feedback's in the other {len(better)}, "
                 f"{_where(pe, better)}." if better else ".")
    else:
        line += " PPO's return is at least velocity feedback's in every paired episode."
    return [line]


def _where(pe: Mapping[str, Any], rows: list[int]) -> str:
    """The seal parameters (ranges) and linear growth rates of episodes ``rows``."""
    def rng(vals: list[float], unit: str) -> str:
        lo, hi = min(vals), max(vals)
        return (f"{lo:.3g}" if lo == hi else f"{lo:.3g} to {hi:.3g}") + unit

    ks = [pe["seal"][i]["k_s"] for i in rows]
    mu = [pe["seal"][i]["mu"] for i in rows]
    g = [pe["linear_growth_rate"][i] for i in rows if pe["linear_growth_rate"][i] is not None]
    return (f"k_s {rng(ks, ' N/m')}, mu {rng(mu, '')}"
            + (f", uncontrolled linear growth {rng(g, ' 1/s')}" if g else ""))


def markdown(doc: Mapping[str, Any]) -> str:
    """``results.md`` of the benchmark document ``doc`` (see ``run.py``)."""
    lines = ["# Controller benchmark", "",
             f"Generated by `python experiments/benchmark/run.py` (mode: {doc['mode']}) with "
             f"the evaluation protocol of docs/evaluation.md: {doc['env']}, "
             f"{doc['episodes']} episodes per cell from protocol seed {doc['seed']} (the same "
             "episodes for every agent), deterministic actions, time limit "
             f"{doc['max_episode_steps'] or 'of the registration (2000 steps = 1 s)'}; env "
             f"kwargs `{doc['env_kwargs']}` ({doc['env_kwargs_source']}). Means with 95% "
             "percentile-bootstrap CIs of the mean over episodes; IQM = interquartile mean; "
             "displacements are true (noise-free) support displacements at 2# and 3#; "
             "effort is the RMS actuator force; 'final growth' is the log-slope of the "
             "non-synchronous RMS over the last half of the episode (negative: decaying).",
             ""]
    if doc["mode"] == "quick":
        lines += ["**Quick mode: a smoke run of the pipeline (2 short episodes per cell); "
                  "its numbers measure nothing.**", ""]
    for case in doc["cases"]:
        lines += _case_table(doc, case)
    lines += _checks(doc)
    ps = doc.get("ppo_seeds")
    if ps and "training" in ps:
        tr = ps["training"]
        failed = "".join(f" Seed {k} failed to train: {v['error'][:200]}."
                         for k, v in tr["seeds"].items() if "error" in v)
        walls = ", ".join(f"{v['wall_s']} s" + (" (reused)" if v.get("reused") else "")
                          for v in tr["seeds"].values() if "wall_s" in v)
        base = ("the tuned defaults otherwise (PPOConfig.tuned" if doc["env"] == V1
                else "the shipped policy's config otherwise (")
        lines += ["## PPO training seeds", "",
                  f"{len(tr['seeds'])} seeds, {tr['config']['total_timesteps']} env steps "
                  f"each, {base}; training env kwargs "
                  f"`{tr['config']['env_kwargs']}`); training + evaluation "
                  f"{ps['wall_s']} s (training per seed: {walls}).{failed}", ""]
    elif ps:
        lines += [f"PPO training seeds: not run ({ps['error']}).", ""]
    if "figure" in doc:
        f = doc["figure"]
        lines += ["## Figure", "", f"![uncontrolled vs controllers]({f['path']})",
                  "",
                  "Default unstable case, first evaluation episode: orbits at 2#, spectra at "
                  "2# and 3# (last half), windowed non-synchronous RMS."
                  + (f" Not shown: {', '.join(f['missing'])}." if f["missing"] else ""), ""]
    m = doc["machine"]
    lines += [f"Wall time {doc['wall_s']} s in all (one BLAS thread; Python {m['python']}, "
              f"{m['platform']}).", ""]
    return "\n".join(lines)
