"""The paper's three showcase experiments (section III.B–D, Figs. 4–6), reproduced and checked.

Each showcase is one bundled base scene (``scenes/bundled/showcase-NAME.yaml``), a few
*variants* of it (changes of :class:`forcelets.Switches`), and the paper's *claims* about
them, measured on the simulated trajectories:

``damping`` (Fig. 4, section III.B): the same movement with state-dependent damping (eq. 18)
    and with damping permanently on. Claims: both reach the target; with permanent damping
    markedly later, ``t_permanent / t_state >= DAMPING_MIN_RATIO`` (the paper: about 3×).
``coupling`` (Fig. 5, section III.C): the same movement with the temporal coupling of the
    orientation to reaching (eq. 13–15) on and off. Claims: both reach; coupling shortens the
    movement by at least ``COUPLING_MIN_SAVING`` (the paper: more than 20 %, almost 2 s); and
    w_γ drops while the arm evades the obstacle: below ``W_LOW`` at a step where the obstacle
    forcelet acts and γ is still above ``GAMMA_LEFT_RAD`` (so not because orienting is done),
    after having been at least ``W_HIGH`` before the obstacle was met.
``joint-limits`` (Fig. 6, section III.D): a movement whose final configuration is close to the
    limit of joint 5 (the elbow, ±π/2) because of the obstacle, with the orientation forcelet
    off and damping permanent (as in the paper), in the three joint-limit modes. Claims:
    ``clip`` reaches the target, runs into the limit (the clamp acts on joint 5) and loses at
    least ``SHARP_DROP_RAD_S`` of θ̇5 in the one step at the limit; ``simple`` (eq. 19–21) does
    not reach the target but cycles: the distance to the target rises again by
    ``CYCLE_RISE_M`` at least ``CYCLE_MIN_EXCURSIONS`` times (approach, pushed away by the
    joint-limit forcelet, approach again); ``combined`` (eq. 22–24) reaches the target without
    touching the limit (the clamp never acts, the margin of joint 5 stays > 0) and smoothly (no
    step within ``NEAR_LIMIT_RAD`` of the limit changes θ̇5 by more than ``SMOOTH_FRACTION`` of
    the clip mode's drop).

How the scenes were found (a seeded search over starts, targets and obstacles, each kept
only where every claim holds with the obstacle moved by ±3 and ±6 mm along x, y and z) is
in :mod:`scenes._showcase_design`; ``python -m scenes._showcase_design NAME`` repeats it.

>>> import scenes.showcases as sc
>>> sc.names()
['damping', 'coupling', 'joint-limits']
>>> result = sc.run("damping")                          # doctest: +SKIP
>>> result.ok, result.summary()                         # doctest: +SKIP
(True, 'damping: state 6.8 s, permanent 19.6 s (2.9x)')
>>> sc.reproduce("damping", "out/")                     # doctest: +SKIP  (out/damping.png, .json)

From the command line: ``workbench showcase NAME --out DIR`` and ``workbench showcase --list``.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from scenes.io import atomic_write, load_bundled
from scenes.scene import Scene
from scenes.simulation import simulate

__all__ = ["Claim", "Result", "SHIFTS_MM", "SHOWCASES", "Showcase", "base_scene", "evaluate", "get", "names",
           "obstacle_shifts", "reproduce", "robustness", "run", "shifted_obstacles", "variant_scenes", "write_figure",
           "write_json"]

# -- thresholds of the claims (the paper's numbers are in the claim texts, next to them)
DAMPING_MIN_RATIO = 2.0  # t_permanent / t_state: "markedly later" (the paper: about 3×)
COUPLING_MIN_SAVING = 0.10  # 1 − t_on / t_off (the paper: more than 20 %)
W_HIGH = 0.9  # w_γ before the obstacle is met
W_LOW = 0.5  # w_γ while evading
GAMMA_LEFT_RAD = 0.1  # rad, γ still to go at the dip (the drop is not because orienting is done)
SHARP_DROP_RAD_S = 0.05  # rad/s lost by θ̇5 in the one step at the limit (2 rad/s² at dt = 25 ms)
CYCLE_RISE_M = 0.03  # m, d rising this much above its last minimum: pushed away from the target
CYCLE_MIN_EXCURSIONS = 5
NEAR_LIMIT_RAD = 0.2  # rad, "near the limit" for the smoothness check (the simple forcelet's range b_lim)
SMOOTH_FRACTION = 1.0 / 3.0  # combined's largest one-step |Δθ̇5| near the limit, at most this × clip's drop
ELBOW = "elbow"  # joint 5 of CoRA


@dataclass(frozen=True)
class Claim:
    """One claim of the paper, as measured: ``holds`` and the number(s) it was judged on."""

    name: str
    text: str
    holds: bool
    measured: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {"name": self.name, "text": self.text, "holds": bool(self.holds), "measured": _plain(self.measured)}


@dataclass(frozen=True)
class Showcase:
    """A showcase: its base scene, its variants (switch changes) and how its claims are judged."""

    name: str
    scene: str  # bundled scene name
    figure: str  # the paper's figure
    title: str
    variants: dict  # variant name → {Switches field: value}
    judge: Callable[[Showcase, dict], tuple[dict, list[Claim], str]]  # runs → (measured, claims, summary)
    plot: Callable[[Any, Result], None]  # (matplotlib Figure, result) → draws


@dataclass
class Result:
    """One showcase run: the trajectories of its variants, the measured numbers and the claims."""

    showcase: Showcase
    scene: Scene
    runs: dict  # variant name → forcelets.Trajectory
    measured: dict
    claims: list
    summary_text: str

    @property
    def ok(self) -> bool:
        """Every claim holds."""
        return all(c.holds for c in self.claims)

    def summary(self) -> str:
        return self.summary_text

    def to_dict(self) -> dict:
        """Everything the JSON file holds (plain types; inf and NaN as None)."""
        sc = self.showcase
        switches = variant_scenes(sc.name, self.scene)
        return _plain({
            "showcase": sc.name,
            "title": sc.title,
            "paper_figure": sc.figure,
            "scene": self.scene.name or sc.scene,
            "summary": self.summary_text,
            "all_claims_hold": self.ok,
            "variants": {name: {"switches": switches[name].switches.as_dict(),
                                "verdict": self.runs[name].verdict.as_dict()} for name in self.runs},
            "measured": self.measured,
            "claims": [c.as_dict() for c in self.claims],
            "gains": self.scene.gains().flat(),
            "dt_s": self.scene.dt_s,
            "duration_s": self.scene.duration_s,
        })


def _plain(value: Any) -> Any:
    """JSON-ready: numpy scalars to Python, inf and NaN to None, tuples to lists."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return [_plain(v) for v in value.tolist()]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    return value


# ---------------------------------------------------------------------------- running


def names() -> list[str]:
    """The showcases, in the paper's order."""
    return list(SHOWCASES)


def get(name: str) -> Showcase:
    try:
        return SHOWCASES[name]
    except KeyError:
        raise KeyError(f"no showcase {name!r} (there are: {', '.join(SHOWCASES)})") from None


def base_scene(name: str) -> Scene:
    """The showcase's bundled base scene (``scenes/bundled/showcase-NAME.yaml``)."""
    return load_bundled(get(name).scene)


def variant_scenes(name: str, scene: Scene | None = None) -> dict[str, Scene]:
    """Variant name → the base scene with that variant's switch changes."""
    sc = get(name)
    scene = base_scene(name) if scene is None else scene
    return {v: scene.with_changes(switches=dataclasses.replace(scene.switches, **changes))
            for v, changes in sc.variants.items()}


def evaluate(name: str, runs: dict, scene: Scene) -> Result:
    """Judge the claims of showcase ``name`` on already simulated ``runs`` (variant → Trajectory)."""
    sc = get(name)
    measured, claims, summary = sc.judge(sc, runs)
    return Result(sc, scene, runs, measured, claims, summary)


def run(name: str, scene: Scene | None = None) -> Result:
    """Simulate every variant of showcase ``name`` (on its bundled scene, or on ``scene``) and judge
    its claims."""
    scene = base_scene(name) if scene is None else scene
    runs = {variant: simulate(vscene) for variant, vscene in variant_scenes(name, scene).items()}
    return evaluate(name, runs, scene)


def shifted_obstacles(scene: Scene, delta_m) -> Scene:
    """The scene with every obstacle moved by ``delta_m`` (3 numbers, m): for robustness checks."""
    delta = np.asarray(delta_m, dtype=float)
    moved = [dataclasses.replace(o, center=np.asarray(o.center, dtype=float) + delta) for o in scene.obstacles]
    return scene.with_changes(obstacles=moved)


SHIFTS_MM = (3.0, 6.0)  # the robustness check moves the obstacles by ± these along x, y and z


def obstacle_shifts(shifts_mm=SHIFTS_MM) -> list[np.ndarray]:
    """The obstacle displacements (m) of the robustness check: ± each of ``shifts_mm`` along x, y, z."""
    return [sign * mm * 1e-3 * axis for axis in np.eye(3) for mm in shifts_mm for sign in (1.0, -1.0)]


def robustness(name: str, scene: Scene | None = None, shifts_mm=SHIFTS_MM) -> list[tuple[tuple, Result]]:
    """Showcase ``name`` re-run with its obstacles moved by ± ``shifts_mm`` along x, y and z:
    [(shift in mm, result)], so that a claim that holds only at a knife edge shows."""
    scene = base_scene(name) if scene is None else scene
    out = []
    for delta in obstacle_shifts(shifts_mm):
        out.append((tuple(float(round(x * 1e3, 3)) + 0.0 for x in delta), run(name, shifted_obstacles(scene, delta))))
    return out


def write_json(result: Result, path: str | Path) -> Path:
    path = Path(path)
    atomic_write(path, (json.dumps(result.to_dict(), indent=2, allow_nan=False) + "\n").encode("utf-8"))
    return path


def write_figure(result: Result, path: str | Path) -> Path:
    """The figure in the manner of the paper's (PNG, matplotlib's Agg canvas; no pyplot state)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    path = Path(path)
    fig = Figure(figsize=(8.0, 6.4), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    result.showcase.plot(fig, result)
    verdict = "every claim holds" if result.ok else "NOT every claim holds"
    fig.suptitle(f"{result.showcase.title} ({result.showcase.figure} of the paper): {verdict}", fontsize=10)
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    atomic_write(path, buf.getvalue())
    return path


def reproduce(name: str, out_dir: str | Path, scene: Scene | None = None) -> tuple[Result, Path, Path]:
    """Run showcase ``name`` and write ``OUT/NAME.png`` and ``OUT/NAME.json``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result = run(name, scene)
    png = write_figure(result, out / f"{name}.png")
    js = write_json(result, out / f"{name}.json")
    return result, png, js


# ---------------------------------------------------------------------------- measurements


def _reached(traj) -> bool:
    return traj.verdict.outcome == "reached"


def _time(traj) -> float:
    return float(traj.verdict.time_s)


def _reaches(name: str, text: str, traj) -> Claim:
    """The claim that a variant reaches the target, judged on its verdict."""
    return Claim(name, text, _reached(traj), {"outcome": traj.verdict.outcome, "time_s": _time(traj)})


def _joint(traj, name: str = ELBOW) -> int:
    names_ = tuple(traj.joint_names)
    return names_.index(name) if name in names_ else 4


def _margin(traj, j: int) -> np.ndarray:
    return np.minimum(traj.margin_upper[:, j], traj.margin_lower[:, j])


def limit_drops(traj, j: int) -> np.ndarray:
    """|Δθ̇_j| of every step that arrives at a limit of joint j (the clamp zeroes the velocity into it)."""
    m = _margin(traj, j)
    at = m <= 1e-12
    idx = np.where(at[1:] & ~at[:-1])[0]
    return np.abs(traj.dq[idx + 1, j] - traj.dq[idx, j])


def largest_step_near_limit(traj, j: int, near_rad: float = NEAR_LIMIT_RAD) -> float:
    """The largest one-step |Δθ̇_j| among steps that end within ``near_rad`` of a limit of joint j."""
    m = _margin(traj, j)
    jumps = np.abs(np.diff(traj.dq[:, j]))
    sel = m[1:] < near_rad
    return float(jumps[sel].max()) if sel.any() else 0.0


def excursions(d: np.ndarray, rise_m: float = CYCLE_RISE_M) -> int:
    """How often d rises by ``rise_m`` above its running minimum (then the minimum starts anew):
    approach, be pushed away, approach again."""
    count, low, armed = 0, float(d[0]), False
    for x in map(float, d):
        if x < low:
            low, armed = x, True
        elif armed and x > low + rise_m:
            count, low, armed = count + 1, x, False
    return count


def coupling_dip(traj) -> dict:
    """w_γ before the obstacle is met, and its lowest value while the obstacle forcelet acts with
    γ > GAMMA_LEFT_RAD still to go."""
    evading = traj.mag_obstacles > 0.0
    out: dict[str, Any] = {"obstacle_met_s": None, "w_before": None, "w_min_evading": None, "dip_s": None,
                           "gamma_at_dip_rad": None, "evading_s": float(evading.sum() * (traj.t[1] - traj.t[0]))
                           if len(traj) > 1 else 0.0}
    if not evading.any():
        return out
    first = int(np.argmax(evading))
    out["obstacle_met_s"] = float(traj.t[first])
    out["w_before"] = float(traj.w_gamma[:first + 1].max())
    idx = np.where(evading & (traj.gamma > GAMMA_LEFT_RAD))[0]
    if len(idx):
        k = int(idx[np.argmin(traj.w_gamma[idx])])
        out.update(w_min_evading=float(traj.w_gamma[k]), dip_s=float(traj.t[k]), gamma_at_dip_rad=float(traj.gamma[k]))
    return out


# ---------------------------------------------------------------------------- the judges


def _judge_damping(sc: Showcase, runs: dict) -> tuple[dict, list[Claim], str]:
    st, pm = runs["state"], runs["permanent"]
    ratio = _time(pm) / _time(st) if _reached(st) and _reached(pm) else math.nan
    measured = {"state_time_s": _time(st), "permanent_time_s": _time(pm), "ratio": ratio,
                "state_outcome": st.verdict.outcome, "permanent_outcome": pm.verdict.outcome}
    claims = [
        _reaches("state_reaches", "with state-dependent damping (eq. 18) the movement completes", st),
        _reaches("permanent_reaches", "with permanent damping it completes as well", pm),
        Claim("permanent_markedly_later",
              f"with permanent damping it completes markedly later: t_permanent / t_state >= "
              f"{DAMPING_MIN_RATIO:g} (the paper: about 3x)",
              bool(ratio >= DAMPING_MIN_RATIO), {"ratio": ratio, "threshold": DAMPING_MIN_RATIO}),
    ]
    summary = (f"damping: state {_time(st):.1f} s, permanent {_time(pm):.1f} s ({ratio:.1f}x)"
               if math.isfinite(ratio) else
               f"damping: state {st.verdict.outcome} at {_time(st):.1f} s, permanent {pm.verdict.outcome} "
               f"at {_time(pm):.1f} s")
    return measured, claims, summary


def _judge_coupling(sc: Showcase, runs: dict) -> tuple[dict, list[Claim], str]:
    on, off = runs["coupled"], runs["uncoupled"]
    both = _reached(on) and _reached(off)
    saving = 1.0 - _time(on) / _time(off) if both else math.nan
    dip = coupling_dip(on)
    w_ok = (dip["w_before"] is not None and dip["w_min_evading"] is not None
            and dip["w_before"] >= W_HIGH and dip["w_min_evading"] <= W_LOW)
    measured = {"coupled_time_s": _time(on), "uncoupled_time_s": _time(off), "saving": saving,
                "saved_s": _time(off) - _time(on) if both else math.nan,
                "coupled_outcome": on.verdict.outcome, "uncoupled_outcome": off.verdict.outcome,
                "initial_gamma_rad": float(on.gamma[0]), **{f"w_gamma_{k}": v for k, v in dip.items()}}
    claims = [
        _reaches("coupled_reaches", "with the temporal coupling (eq. 13-15) the movement completes", on),
        _reaches("uncoupled_reaches", "with the orientation forcelet always on it completes as well", off),
        Claim("coupling_shortens",
              f"coupling the orientation to reaching shortens the movement by at least "
              f"{COUPLING_MIN_SAVING:.0%} (the paper: more than 20 %, almost 2 s)",
              bool(saving >= COUPLING_MIN_SAVING), {"saving": saving, "threshold": COUPLING_MIN_SAVING}),
        Claim("w_gamma_drops_while_evading",
              f"w_gamma drops while the arm evades the obstacle: from >= {W_HIGH:g} before the obstacle is "
              f"met to <= {W_LOW:g} while the obstacle forcelet acts (gamma > {GAMMA_LEFT_RAD:g} rad still to go)",
              bool(w_ok), dip),
    ]
    if both:
        summary = (f"coupling: on {_time(on):.1f} s, off {_time(off):.1f} s ({saving:.0%} shorter); "
                   f"w_gamma {_fmt(dip['w_before'])} -> {_fmt(dip['w_min_evading'])} while evading")
    else:
        summary = (f"coupling: on {on.verdict.outcome} at {_time(on):.1f} s, off {off.verdict.outcome} "
                   f"at {_time(off):.1f} s")
    return measured, claims, summary


def _fmt(x) -> str:
    return "n/a" if x is None else f"{x:.2f}"


def _judge_joint_limits(sc: Showcase, runs: dict) -> tuple[dict, list[Claim], str]:
    clip, simple, comb = runs["clip"], runs["simple"], runs["combined"]
    j = _joint(clip)
    drops = limit_drops(clip, j)
    drop = float(drops.max()) if len(drops) else 0.0
    clip_m5 = float(_margin(clip, j).min())
    simple_exc = excursions(simple.d)
    comb_m5 = float(_margin(comb, j).min())
    comb_step = largest_step_near_limit(comb, j)
    dt = float(clip.t[1] - clip.t[0]) if len(clip) > 1 else math.nan
    measured = {
        "joint": clip.joint_names[j] if clip.joint_names else str(j + 1),
        "clip_outcome": clip.verdict.outcome, "clip_time_s": _time(clip), "clip_clamp_events": clip.verdict.clamp_events,
        "clip_min_margin_rad": clip_m5, "clip_limit_arrivals": int(len(drops)),
        "clip_drop_rad_s": drop, "clip_drop_rad_s2": drop / dt if dt > 0 else math.nan,
        "clip_final_angle_rad": float(clip.q[-1, j]),
        "clip_joints_at_limit": [clip.joint_names[k] if clip.joint_names else str(k + 1)
                                 for k in range(clip.q.shape[1]) if _margin(clip, k).min() <= 1e-12],
        "simple_outcome": simple.verdict.outcome, "simple_time_s": _time(simple),
        "simple_excursions": simple_exc, "simple_min_margin_rad": float(_margin(simple, j).min()),
        "simple_final_distance_m": float(simple.verdict.final_distance_m),
        "simple_min_distance_m": float(simple.d.min()),
        "combined_outcome": comb.verdict.outcome, "combined_time_s": _time(comb),
        "combined_clamp_events": comb.verdict.clamp_events, "combined_min_margin_rad": comb_m5,
        "combined_final_angle_rad": float(comb.q[-1, j]),
        "combined_largest_step_near_limit_rad_s": comb_step,
        "smoothness_ratio": drop / comb_step if comb_step > 0 else math.inf,
    }
    claims = [
        Claim("clip_reaches", "clip: the target is reached", _reached(clip),
              {"outcome": clip.verdict.outcome, "time_s": _time(clip)}),
        Claim("clip_hits_limit", "clip: joint 5 runs into its limit (the clamp acts on it)",
              bool(clip_m5 <= 1e-12 and clip.verdict.clamp_events > 0),
              {"min_margin_rad": clip_m5, "clamp_events": clip.verdict.clamp_events}),
        Claim("clip_sharp_drop",
              f"clip: the velocity of joint 5 drops sharply at the limit: >= {SHARP_DROP_RAD_S:g} rad/s in one step",
              bool(drop >= SHARP_DROP_RAD_S), {"drop_rad_s": drop, "threshold": SHARP_DROP_RAD_S}),
        Claim("simple_fails", "simple (eq. 19-21): the target is not reached, the arm keeps moving "
              "(outcome cycle or timeout, not a clamp, collision or rest)",
              simple.verdict.outcome in ("cycle", "timeout"),
              {"outcome": simple.verdict.outcome, "final_distance_m": float(simple.verdict.final_distance_m)}),
        Claim("simple_cycles",
              f"simple: it cycles, approaching the target and being forced away: d rises again by "
              f">= {CYCLE_RISE_M:g} m at least {CYCLE_MIN_EXCURSIONS} times",
              bool(simple_exc >= CYCLE_MIN_EXCURSIONS), {"excursions": simple_exc, "threshold": CYCLE_MIN_EXCURSIONS}),
        Claim("combined_reaches", "combined (eq. 22-24): the target is reached and the clamp never acts",
              bool(_reached(comb) and comb.verdict.clamp_events == 0),
              {"outcome": comb.verdict.outcome, "time_s": _time(comb), "clamp_events": comb.verdict.clamp_events}),
        Claim("combined_keeps_margin", "combined: joint 5 never touches its limit (margin > 0 throughout)",
              bool(comb_m5 > 0.0), {"min_margin_rad": comb_m5}),
        Claim("combined_smooth",
              f"combined: no sharp drop: within {NEAR_LIMIT_RAD:g} rad of the limit no step changes the velocity "
              f"of joint 5 by more than {SMOOTH_FRACTION:.2g} of the clip mode's drop",
              bool(comb_step <= SMOOTH_FRACTION * drop) and drop > 0,
              {"largest_step_rad_s": comb_step, "clip_drop_rad_s": drop}),
    ]
    summary = (f"joint-limits: clip {clip.verdict.outcome} {_time(clip):.1f} s (drop {drop:.2f} rad/s at the limit), "
               f"simple {simple.verdict.outcome} ({simple_exc} pushes back), combined {comb.verdict.outcome} "
               f"{_time(comb):.1f} s (margin >= {comb_m5:.3f} rad, {comb.verdict.clamp_events} clamp events)")
    return measured, claims, summary


# ---------------------------------------------------------------------------- the figures


def _mark_end(ax, traj, color) -> None:
    if _reached(traj):
        ax.axvline(_time(traj), color=color, lw=0.8, ls=":")


def _plot_damping(fig, result: Result) -> None:
    axes = fig.subplots(2, 1, sharex=True)
    labels = {"state": "state-dependent damping (eq. 18)", "permanent": "damping permanently on"}
    for ax, variant in zip(axes, ("state", "permanent")):
        traj = result.runs[variant]
        for i in range(traj.q.shape[1]):
            ax.plot(traj.t, traj.q[:, i], lw=1.1, label=f"θ{i + 1}")
        _mark_end(ax, traj, "k")
        ax.set_title(f"{labels[variant]}: {traj.verdict.outcome} at {_time(traj):.1f} s", fontsize=9)
        ax.set_ylabel("joint angles θ (rad)")
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=8, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, 1.32), frameon=False)
    axes[1].set_xlabel("time (s)")


def _plot_coupling(fig, result: Result) -> None:
    axes = fig.subplots(2, 1, sharex=True)
    labels = {"uncoupled": "orientation forcelet always on", "coupled": "orientation coupled to reaching (eq. 15)"}
    for ax, variant in zip(axes, ("uncoupled", "coupled")):
        traj = result.runs[variant]
        evading = traj.mag_obstacles > 0.0
        ax.fill_between(traj.t, 0, 1, where=evading, color="orange", alpha=0.18, lw=0,
                        transform=ax.get_xaxis_transform(), label="obstacle forcelet acts")
        ax.plot(traj.t, traj.gamma, color="tab:blue", lw=1.3, label="γ (rad)")
        ax.plot(traj.t, traj.w_gamma, color="tab:green", lw=1.3, label="w_γ")
        ax.plot(traj.t, traj.d / traj.d[0], color="tab:red", lw=1.3, label="d / d(0)")
        _mark_end(ax, traj, "k")
        ax.set_title(f"{labels[variant]}: {traj.verdict.outcome} at {_time(traj):.1f} s", fontsize=9)
        ax.set_ylim(-0.05, max(1.65, float(traj.gamma.max()) + 0.05))
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=4, fontsize=8, loc="upper right")
    axes[1].set_xlabel("time (s)")


def _plot_joint_limits(fig, result: Result) -> None:
    axes = fig.subplots(2, 1, sharex=True)
    colors = {"clip": "tab:blue", "simple": "tab:red", "combined": "tab:green"}
    labels = {"clip": "clip (no forcelet)", "simple": "simple (eq. 21)", "combined": "combined (eq. 24)"}
    clip = result.runs["clip"]
    j = _joint(clip)
    q_end = float(clip.q[-1, j])
    for variant, traj in result.runs.items():
        c = colors.get(variant)
        axes[0].plot(traj.t, traj.q[:, j], color=c, lw=1.2,
                     label=f"{labels.get(variant, variant)}: {traj.verdict.outcome} at {_time(traj):.1f} s")
        axes[1].plot(traj.t, traj.dq[:, j], color=c, lw=1.0)
        _mark_end(axes[0], traj, c)
    drops_at = np.where((_margin(clip, j)[1:] <= 1e-12) & (_margin(clip, j)[:-1] > 1e-12))[0]
    if len(drops_at):
        axes[1].plot(clip.t[drops_at], clip.dq[drops_at, j], "o", mfc="none", color=colors["clip"], ms=7,
                     label="clip: the clamp stops θ5 at the limit")
        axes[1].legend(fontsize=8, loc="upper right")
    robot_limit = math.pi / 2
    try:
        robot = result.scene.load_robot()
        robot_limit = float(robot.upper_rad[j] if q_end >= 0 else robot.lower_rad[j])
    except Exception:  # pragma: no cover - the scene loaded once already
        robot_limit = math.copysign(robot_limit, q_end)
    axes[0].axhline(robot_limit, color="k", ls="--", lw=1.0, label=f"limit θ5 = {robot_limit:+.3f} rad")
    axes[0].set_ylabel("θ5, elbow (rad)")
    axes[0].legend(fontsize=8, loc="best")
    axes[1].axhline(0.0, color="k", lw=0.6)
    axes[1].set_ylabel("θ̇5 (rad/s)")
    axes[1].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].set_title("elbow angle in the three joint-limit modes (orientation off, damping permanent)", fontsize=9)


SHOWCASES: dict[str, Showcase] = {
    "damping": Showcase(
        name="damping", scene="showcase-damping", figure="Fig. 4",
        title="Effect of state-dependent damping",
        variants={"state": {"damping": "state"}, "permanent": {"damping": "permanent"}},
        judge=_judge_damping, plot=_plot_damping),
    "coupling": Showcase(
        name="coupling", scene="showcase-coupling", figure="Fig. 5",
        title="Temporal coupling of orientation to reaching",
        variants={"coupled": {"coupling": True}, "uncoupled": {"coupling": False}},
        judge=_judge_coupling, plot=_plot_coupling),
    "joint-limits": Showcase(
        name="joint-limits", scene="showcase-joint-limits", figure="Fig. 6",
        title="Joint limit avoidance",
        # as in the paper: the orientation forcelet off and damping permanent, to isolate the joint limits
        variants={mode: {"joint_limits": mode, "orientation": False, "damping": "permanent"}
                  for mode in ("clip", "simple", "combined")},
        judge=_judge_joint_limits, plot=_plot_joint_limits),
}
