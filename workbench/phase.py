"""The phase view: the behavioural variables of reaching against their rates, with the regimes.

Two panels of one image (matplotlib, drawn off the GUI thread after a result): the heading φ
against φ̇, with the transport regime's law φ̇ = −α_φ sin φ (eq. 7) drawn as the curve states
relax onto; and d against ḋ, with the regime thresholds a_d and b_d (eq. 4–6: pure stabilization
below a_d, pure transport above b_d) and the transport speed ḋ = −v_des (eq. 8). The (d, ḋ)
projection shows the attractor best: in transport the state runs along the line ḋ = −v_des (the
speed's attractor), inside a_d it falls into the fixed point (0, 0) of the stabilization's damped
oscillator (eq. 9), so both regimes and the switch between them are visible in one curve; φ is
undefined when the tool rests, so its panel shows only the transport part. Colour follows time
(dark early, light late); a stuck or cycling movement shows as a knot away from (0, 0).
"""

from __future__ import annotations

import io
import threading

import numpy as np
import viser

from workbench.failure_view import _finish, _restart

HELP = ("**Phase view.** Left: heading φ against φ̇ with the transport law φ̇ = −α_φ sin φ (eq. 7). Right: "
        "distance d against ḋ with the regime thresholds a_d, b_d and the transport speed −v_des. The right "
        "one shows the attractor best: transport runs along ḋ = −v_des, stabilization falls into (0, 0); "
        "colour follows time, a failure is a knot away from the origin.")


def phase_columns(traj, dt_s: float) -> dict[str, np.ndarray]:
    """φ, φ̇, d, ḋ per recorded step (rates by central differences)."""
    phi = np.asarray(traj.phi, dtype=float)
    d = np.asarray(traj.d, dtype=float)
    if len(d) < 2:
        return {"phi": phi, "dphi": np.zeros_like(phi), "d": d, "dd": np.zeros_like(d)}
    return {"phi": phi, "dphi": np.gradient(phi, dt_s), "d": d, "dd": np.gradient(d, dt_s)}


def render_png(traj, scene, width_px: int = 880, height_px: int = 400) -> bytes:
    """The two panels as a PNG (Figure objects, never pyplot)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    g = scene.gains().reaching
    cols = phase_columns(traj, float(scene.dt_s))
    fig = Figure(figsize=(width_px / 100.0, height_px / 100.0), dpi=100)
    FigureCanvasAgg(fig)
    ax_phi, ax_d = fig.subplots(1, 2)
    colors = np.linspace(0.0, 1.0, len(traj))
    moving = np.asarray(traj.speed) > 1e-3
    ax_phi.plot(cols["phi"][moving], cols["dphi"][moving], color="0.8", lw=0.5, zorder=0)
    ax_phi.scatter(cols["phi"][moving], cols["dphi"][moving], c=colors[moving], cmap="viridis", s=4)
    phis = np.linspace(0.0, max(float(np.nanmax(cols["phi"][moving], initial=0.5)), 0.5), 100)
    ax_phi.plot(phis, -g.alpha_phi * np.sin(phis), color="#d62728", lw=1.2, label="φ̇ = −α_φ sin φ")
    ax_phi.set_xlabel("φ (rad)")
    ax_phi.set_ylabel("φ̇ (rad/s)")
    rates = cols["dphi"][moving]
    low = float(np.nanpercentile(rates, 2)) if rates.size else 0.0
    high = float(np.nanpercentile(rates, 98)) if rates.size else 0.0
    ax_phi.set_ylim(min(-1.1 * g.alpha_phi, low), max(2.0, high))
    ax_phi.legend(loc="upper right", fontsize=8)
    ax_phi.set_title("heading", fontsize=10)
    ax_d.plot(cols["d"], cols["dd"], color="0.8", lw=0.5, zorder=0)
    ax_d.scatter(cols["d"], cols["dd"], c=colors, cmap="viridis", s=4)
    ax_d.axvspan(0.0, g.a_d, color="#2ca02c", alpha=0.12, label=f"stabilization (d < a_d = {g.a_d:g} m)")
    ax_d.axvspan(g.b_d, max(float(np.nanmax(cols["d"])), g.b_d) * 1.05, color="#1f77b4", alpha=0.08,
                 label=f"transport (d > b_d = {g.b_d:g} m)")
    ax_d.axhline(-g.v_des, color="#1f77b4", lw=1.0, ls="--", label=f"ḋ = −v_des = {-g.v_des:g} m/s")
    ax_d.plot([0.0], [0.0], "k+", ms=10)
    ax_d.set_xlabel("d (m)")
    ax_d.set_ylabel("ḋ (m/s)")
    ax_d.legend(loc="lower right", fontsize=7)
    ax_d.set_title("distance: the attractor at (0, 0)", fontsize=10)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


class PhaseView:
    """The phase image in its own folder, redrawn on a thread once the results settle (SETTLE_S)."""

    def __init__(self, server: viser.ViserServer):
        gui = server.gui
        with gui.add_folder("Phase view", expand_by_default=False) as self.folder:
            gui.add_markdown(f"<small>{HELP}</small>")
            self.image = gui.add_image(np.full((40, 88, 3), 255, dtype=np.uint8), format="png")
        self._latest = None
        self._lock = threading.Lock()
        self.drawn = threading.Event()

    def show(self, shown) -> None:
        with self._lock:
            self._latest = shown
            self.drawn.clear()
        self._timer = _restart(getattr(self, "_timer", None), self._draw, shown)

    def close(self) -> None:
        _finish(getattr(self, "_timer", None))

    def _draw(self, shown) -> None:
        import matplotlib.image

        png = render_png(shown.traj, shown.scene)
        with self._lock:
            if self._latest is not shown:
                return
        rgb = (matplotlib.image.imread(io.BytesIO(png))[..., :3] * 255).astype(np.uint8)
        self.image.image = rgb
        self.drawn.set()
