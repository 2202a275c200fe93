"""matplotlib figures (at the edge: nothing here is imported by the solver)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_grid(grid, path: str | Path, title: str = "") -> Path:
    """x-y and x-z views of a grid: near the wing (top) and the whole domain (bottom)."""
    plt = _pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(13, 9))
    x = grid.x
    j_root = int(np.argmin(np.abs(grid.y)))
    pf = grid.planform
    span_lo = -(pf.left.root_y + pf.left.semispan) if grid.span == "full" else 0.0
    span_hi = pf.right.root_y + pf.right.semispan
    for row, zoom in enumerate((True, False)):
        ax = axes[row, 0]
        ax.plot(x, grid.y[None, :].repeat(x.shape[0], 0), color="0.55", lw=0.4)
        ax.plot(x.T, grid.y[:, None].repeat(x.shape[0], 1), color="0.55", lw=0.4)
        for p in (pf.panels if grid.span == "full" else (pf.right,)):
            ax.plot(*pf.outline(p), color="C3", lw=1.5)
        ax.set_aspect("equal")
        ax.set_xlabel("x / c")
        ax.set_ylabel("y / c")
        ax.set_title(("x-y grid near the wing" if zoom else "x-y grid, whole domain")
                     + "  (planform in red)")
        xz = x[:, j_root]
        ax2 = axes[row, 1]
        for zk in grid.z:
            ax2.plot([xz[0], xz[-1]], [zk, zk], color="0.55", lw=0.4)
        for xi in xz:
            ax2.plot([xi, xi], [grid.z[0], grid.z[-1]], color="0.55", lw=0.4)
        x_le, c = grid.x_le[j_root], grid.chord[j_root]
        ax2.plot([x_le, x_le + c], [0, 0], color="C3", lw=2)
        ax2.set_xlabel("x / c")
        ax2.set_ylabel("z / c")
        ax2.set_title(f"x-z grid at y = {grid.y[j_root]:.3f}" + (" (near the wing)" if zoom else ""))
        if zoom:
            x0, x1 = grid.x_le.min() - 0.5, (grid.x_le + grid.chord).max() + 0.5
            ax.set_xlim(x0, x1)
            ax.set_ylim(span_lo - 0.5, span_hi + 0.5)
            ax2.set_xlim(x_le - 0.3 * c, x_le + 1.3 * c)
            ax2.set_ylim(-0.4 * c, 0.4 * c)
            ax2.set_aspect("equal")
    nx, ny, nz = grid.shape
    fig.suptitle(f"{title}  grid {nx} x {ny} x {nz}".strip())
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _zero_to_round_off(ax, values, scale: float = 1.0, tiny: float = 1e-10) -> None:
    """A quantity that is zero to round-off (a non-lifting case's cl) gets a fixed axis and
    a note, not an axis of 1e-17 that makes round-off look like data."""
    v = np.asarray(values, dtype=float)
    if v.size and np.all(np.isfinite(v)) and np.max(np.abs(v)) < tiny * scale:
        ax.set_ylim(-scale, scale)
        ax.text(0.5, 0.75, "zero (round-off)", transform=ax.transAxes, ha="center", va="center",
                color="0.4")


def plot_run(out_dir, grid, steady, forced=None, title: str = ""):
    """Figures of a run, each titled with the state it shows: cp_stations.png (steady Cp),
    cp_harmonic.png (first harmonic of Delta Cp, with a motion), span_loads.png (3-D:
    steady and harmonic sectional loads), convergence.png (steady march) and
    response.png (CL and the motion against tau)."""
    from . import loads as L
    plt = _pyplot()
    out = Path(out_dir)
    stations = np.nonzero(grid.span_mask)[0]
    pick = stations if stations.size <= 4 else stations[np.linspace(0, stations.size - 1, 4)
                                                          .round().astype(int)]
    on = (grid.xi > 0) & (grid.xi < 1)
    where = (lambda j: "2-D section") if grid.span == "2d" else (lambda j: f"y = {grid.y[j]:.3f}")
    width = max(4.2 * len(pick), 7.0)  # room for the title over one station
    fig, axes = plt.subplots(1, len(pick), figsize=(width, 3.8), squeeze=False)
    for ax, j in zip(axes[0], pick):
        ax.plot(grid.xi[on], steady.cp_upper[on, j], "C0.-", label="upper")
        ax.plot(grid.xi[on], steady.cp_lower[on, j], "C3.-", label="lower")
        ax.invert_yaxis()
        ax.set_xlabel("x / c (local)")
        ax.set_ylabel("Cp")
        ax.set_title(where(j))
        ax.grid(alpha=0.3)
    axes[0][0].legend()
    fig.suptitle(f"{title}: steady surface pressure")
    fig.tight_layout()
    fig.savefig(out / "cp_stations.png", dpi=110)
    plt.close(fig)

    if forced is not None:
        per = "per radian" if forced.motion == "pitch" else "per chord"
        dcp = forced.cp_harmonic[1] - forced.cp_harmonic[0]
        fig, axes = plt.subplots(2, len(pick), figsize=(width, 6.4), squeeze=False,
                                 sharex=True)
        for n, j in enumerate(pick):
            axes[0][n].plot(grid.xi[on], np.abs(dcp[on, j]), "C0.-")
            axes[1][n].plot(grid.xi[on], np.degrees(np.angle(dcp[on, j])), "C1.-")
            axes[0][n].set_title(where(j))
            axes[1][n].set_xlabel("x / c (local)")
            for ax in (axes[0][n], axes[1][n]):
                ax.grid(alpha=0.3)
        axes[0][0].set_ylabel(f"|Delta Cp| {per}")
        axes[1][0].set_ylabel("phase, deg (lead +)")
        fig.suptitle(f"{title}: first harmonic of Delta Cp, {forced.motion} at "
                     f"k = {forced.reduced_frequency:g} (last cycle)")
        fig.tight_layout()
        fig.savefig(out / "cp_harmonic.png", dpi=110)
        plt.close(fig)

    if grid.span != "2d":  # a 2-D section has one station: its loads are in the summary
        ncol = 2 if forced is None else 4
        fig, axes = plt.subplots(1, ncol, figsize=(4.2 * ncol, 3.6))
        # a NaN between the panels, so that no line is drawn across a body
        gap = np.nonzero(np.diff(stations) > 1)[0] + 1
        stations = np.insert(stations, gap, -1)
        y = np.where(stations >= 0, grid.y[stations], np.nan)
        axes[0].plot(y, steady.cl[stations], "o-")
        axes[0].set_ylabel("cl, steady")
        _zero_to_round_off(axes[0], steady.cl[stations])
        axes[1].plot(y, steady.cm[stations], "o-")
        axes[1].set_ylabel("cm, steady")
        _zero_to_round_off(axes[1], steady.cm[stations])
        if forced is not None:
            axes[2].plot(y, np.abs(forced.cl_harmonic[stations]), "o-", label="|cl|")
            axes[2].plot(y, np.abs(forced.cm_harmonic[stations]), "s-", label="|cm|")
            axes[2].set_ylabel(f"first harmonic {per} (k = {forced.reduced_frequency:g})")
            axes[2].legend()
            axes[3].plot(y, np.degrees(np.angle(forced.cl_harmonic[stations])), "o-", label="cl")
            axes[3].plot(y, np.degrees(np.angle(forced.cm_harmonic[stations])), "s-", label="cm")
            axes[3].set_ylabel("first-harmonic phase, deg (lead +)")
            axes[3].legend()
        for ax in axes:
            ax.set_xlabel("y / c")
            ax.grid(alpha=0.3)
        fig.suptitle(f"{title}: spanwise loads")
        fig.tight_layout()
        fig.savefig(out / "span_loads.png", dpi=110)
        plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    st = steady.result
    if st.residual:
        it, r = zip(*st.residual)
        axes[0].semilogy(it, np.maximum(np.asarray(r), 1e-300))
        _, g = zip(*st.circulation)
        axes[1].plot(it, g)
        # zero below 1e-9 (a section cl of about 2e-9): the mixed march's round-off in
        # Gamma reaches 3e-13 on AGARD 445.6 at M 1.072, which 1e-13 drew as data
        _zero_to_round_off(axes[1], g, scale=1e-3, tiny=1e-6)
    axes[0].set_xlabel("iteration")
    axes[0].set_ylabel("max |R|")
    axes[1].set_xlabel("iteration")
    axes[1].set_ylabel("Gamma at the trailing edge (mid station)")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(f"{title}: steady convergence")
    fig.tight_layout()
    fig.savefig(out / "convergence.png", dpi=110)
    plt.close(fig)

    if forced is not None:
        CL, _ = L.total_loads(grid, forced.cl, forced.cm)
        fig, ax = plt.subplots(figsize=(8, 3.6))
        ax.plot(forced.tau, CL, "C0-", label="CL")
        ax.set_xlabel("tau = t U / c")
        ax.set_ylabel("CL")
        ax2 = ax.twinx()
        ax2.plot(forced.tau, forced.q, "C3--", lw=0.8, label=f"q ({forced.motion})")
        ax2.set_ylabel(f"q ({'rad' if forced.motion == 'pitch' else 'chords'})")
        ax.grid(alpha=0.3)
        ax.set_title(f"{title}: response to {forced.motion} at k = {forced.reduced_frequency:g}")
        fig.tight_layout()
        fig.savefig(out / "response.png", dpi=110)
        plt.close(fig)


def plot_body_cp(body_surface, path: str | Path, title: str = "", stations: int = 4) -> Path:
    """Body surface Cp (like Guruswamy & Tu's Fig. 4): along the top, side and bottom
    generators against x, and round a few stations against the polar angle."""
    plt = _pyplot()
    bs = body_surface
    on = bs.radius > 0
    x0, x1 = bs.x[on].min(), bs.x[on].max()
    s = (bs.x - x0) / (x1 - x0)
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 4.4))
    for angle, name, style in ((90, "top", "C0.-"), (0, "side", "C2.-"), (-90, "bottom", "C3.-")):
        cp = bs.cp_generator(angle)
        ax.plot(s, cp, style, ms=3, label=f"{name} ({angle:+d} deg)")
    ax.invert_yaxis()
    ax.set_xlabel("x / L (nose to tail)")
    ax.set_ylabel("Cp")
    ax.set_title("body generators")
    ax.grid(alpha=0.3)
    ax.legend()
    angles = np.linspace(-180, 180, 73)
    cmap = bs.cp_map(angles)
    idx = np.nonzero(on)[0]
    pick = [idx[int(round(f * (idx.size - 1)))] for f in np.linspace(0.15, 0.85, stations)]
    for n, i in enumerate(pick):
        ax2.plot(angles, cmap[:, i], f"C{n}-", label=f"x / L = {s[i]:.2f}")
    ax2.invert_yaxis()
    ax2.set_xlabel("polar angle theta, deg (90 = top, 0 = side, -90 = bottom)")
    ax2.set_ylabel("Cp")
    ax2.set_xticks(np.arange(-180, 181, 45))
    ax2.set_title("round stations")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_modes(model, path: str | Path, title: str = "") -> Path:
    """Contour plots of mode shapes on the planform, one panel per mode (like the paper's
    Figs. 7, 8 and 16): deflection h_i(x, y), each normalised by its largest |h|; span
    across, leading edge up."""
    import matplotlib.tri as mtri
    plt = _pyplot()
    n = model.n_modes
    x, y = model.points[:, 0], model.points[:, 1]
    tri = mtri.Triangulation(y, x)
    # keep triangles on the planform: not across the body between the panel roots, not
    # ahead of a swept leading edge or behind the trailing edge (the hull is not the wing)
    ay = np.abs(y)
    stations = np.unique(np.round(ay, 9))
    x_lo = np.array([x[np.isclose(ay, s, atol=1e-9)].min() for s in stations])
    x_hi = np.array([x[np.isclose(ay, s, atol=1e-9)].max() for s in stations])
    cx, cy = x[tri.triangles].mean(axis=1), np.abs(y[tri.triangles].mean(axis=1))
    slack = 1e-6 * max(np.ptp(x), 1e-9)
    off = ((cx < np.interp(cy, stations, x_lo) - slack) | (cx > np.interp(cy, stations, x_hi) + slack)
           | (cy < stations[0] - slack))
    tri.set_mask(off)
    aspect = max(np.ptp(y), 1e-9) / max(np.ptp(x), 1e-9)
    cols = 1 if aspect > 3 else 2 if aspect > 1.2 else 3
    cols = min(cols, n)
    rows = int(np.ceil(n / cols))
    panel_w = 11.0 / cols
    panel_h = panel_w / aspect + 0.9
    fig, axes = plt.subplots(rows, cols, figsize=(11.0 + 1.2, panel_h * rows + 0.8), squeeze=False)
    levels = np.linspace(-1, 1, 21)
    cs = None
    for m in range(rows * cols):
        ax = axes[m // cols, m % cols]
        if m >= n:
            ax.axis("off")
            continue
        h = model.shapes[m] / np.max(np.abs(model.shapes[m]))
        cs = ax.tricontourf(tri, h, levels=levels, cmap="RdBu_r")
        ax.tricontour(tri, h, levels=levels[::2], colors="k", linewidths=0.4)
        ax.set_aspect("equal")
        ax.invert_yaxis()  # leading edge up
        ax.set_xlabel(f"y ({model.length_unit})")
        ax.set_ylabel(f"x ({model.length_unit})")
        ax.set_title(f"{m + 1}: {model.names[m]}, {model.frequencies_hz[m]:.3f} Hz "
                     f"({model.frequencies[m]:.2f} rad/s)", fontsize=9)
    fig.colorbar(cs, ax=axes.ravel().tolist(), shrink=0.8, label="h / max |h|")
    fig.suptitle(title)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def plot_response(path, history, equations, info: dict, title: str = "") -> Path:
    """The generalized coordinates against time (the paper's Figs. 11-13), one panel a
    mode with its identified frequency and damping, and CL below."""
    plt = _pyplot()
    h = history.trimmed()
    n = h.q.shape[1]
    ts = equations.time_scale
    fig, axes = plt.subplots(n + 1, 1, figsize=(8, 1.9 * (n + 1)), sharex=True)
    skip = info["identification"]["skip_fraction"]
    t_skip = h.tau[0] + skip * (h.tau[-1] - h.tau[0]) if h.rows > 1 else h.tau[0]
    for i in range(n):
        ax = axes[i]
        ax.plot(h.tau, h.q[:, i], "C0-", lw=1.0)
        ax.axvspan(h.tau[0], t_skip, color="0.9", lw=0)
        m = info["modes"][i] if i < len(info["modes"]) else {}
        label = equations.names[i] if i < len(equations.names) else f"q{i + 1}"
        if m.get("damping_ratio") is not None:
            label += (f": omega c/U = {m['frequency']:.4f} ({m['frequency_hz']:.3g} Hz), "
                      f"zeta = {m['damping_ratio']:+.4f}")
            ld = info.get("least_damped")
            if (ld is not None and m["frequency"] != ld["frequency"]
                    and m.get("least_damped_amplitude") and m.get("amplitude")):
                label += (f"; least-damped pole {m['least_damped_amplitude'] / m['amplitude']:.2g}"
                          " of the dominant pole's amplitude")
        ax.set_title(label, fontsize=9, loc="left")
        ax.set_ylabel(f"q{i + 1}")
        ax.grid(alpha=0.3)
    axes[n].plot(h.tau, h.CL, "C2-", lw=1.0)
    axes[n].set_ylabel("CL")
    axes[n].grid(alpha=0.3)
    axes[n].set_xlabel(f"tau = t U / c   (1 tau = {ts:.4g} s; shaded: start-up left out of "
                       "the fit)")
    ld = info.get("least_damped")
    verdict = "" if ld is None else (
        f"least-damped zeta = {ld['damping_ratio']:+.4f} at omega c/U = {ld['frequency']:.4f}"
        + (f" (strongest in {ld['strongest_in']})" if ld.get("strongest_in") else "") + ": "
        + ("GROWING (beyond flutter)" if ld["damping_ratio"] < 0 else "decaying"))
    fig.suptitle(f"{title}: aeroelastic response" + (f"\n{verdict}" if verdict else ""),
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def plot_flutter(out, sweep, title: str = "") -> list:
    """vg.png: damping ratio and frequency of each generalized coordinate's dominant mode
    (and the least-damped one) against the sweep variable, the flutter point marked, one
    colour a Mach number; boundary.png with several Mach numbers."""
    plt = _pyplot()
    out = Path(out)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True)
    machs = sorted({p["mach"] for p in sweep.points})
    markers = "os^vD<>"
    for c, m in enumerate(machs):
        pts = sorted((p for p in sweep.points if p["mach"] == m), key=lambda p: p["value"])
        v = [p["value"] for p in pts]
        col = f"C{c}"
        a1.plot(v, [np.nan if p["damping_ratio"] is None else p["damping_ratio"] for p in pts],
                "-", color=col, lw=1.5, label=f"M {m:g}: least damped")
        a2.plot(v, [np.nan if p["frequency"] is None else p["frequency"] for p in pts], "-",
                color=col, lw=1.5)
        names = next((p["names"] for p in pts if p.get("names")), [])

        def mode_value(p, i, key):
            m = p["modes"][i] if i < len(p["modes"]) else {}
            return np.nan if m.get(key) is None else m[key]
        for i, nm in enumerate(names):
            z = [mode_value(p, i, "damping_ratio") for p in pts]
            w = [mode_value(p, i, "frequency") for p in pts]
            mk = markers[i % len(markers)]
            a1.plot(v, z, mk, color=col, mfc="none", ms=5, label=f"M {m:g}: {nm}" if c == 0 or
                    len(machs) == 1 else None)
            a2.plot(v, w, mk, color=col, mfc="none", ms=5)
        fp = next((f for f in sweep.flutter if f.mach == m), None)
        if fp is not None and fp.value is not None:
            a1.axvline(fp.value, color=col, ls="--", lw=0.8)
            a1.plot([fp.value], [0.0], "*", color=col, ms=12,
                    label=f"M {m:g}: flutter at {fp.value:.4g}")
            if fp.frequency is not None:
                a2.plot([fp.value], [fp.frequency], "*", color=col, ms=12)
    a1.axhline(0.0, color="k", lw=0.8)
    a1.set_ylabel("damping ratio zeta")
    a1.legend(fontsize=7, ncol=2)
    a1.grid(alpha=0.3)
    a2.set_ylabel("frequency omega c / U")
    a2.set_xlabel(sweep.variable.replace("_", " "))
    a2.grid(alpha=0.3)
    fig.suptitle(f"{title}: damping and frequency against {sweep.variable.replace('_', ' ')}")
    fig.tight_layout()
    fig.savefig(out / "vg.png", dpi=110)
    plt.close(fig)
    paths = [out / "vg.png"]
    found = [f for f in sweep.flutter if f.value is not None]
    if len(machs) > 1 and found:
        fig, (b1, b2) = plt.subplots(2, 1, figsize=(6.5, 6), sharex=True)
        b1.plot([f.mach for f in found], [f.value for f in found], "o-")
        b1.set_ylabel(f"{sweep.variable.replace('_', ' ')} at flutter")
        b2.plot([f.mach for f in found], [f.frequency for f in found], "s-")
        b2.set_ylabel("flutter frequency omega c / U")
        b2.set_xlabel("Mach")
        for ax in (b1, b2):
            ax.grid(alpha=0.3)
        fig.suptitle(f"{title}: flutter boundary")
        fig.tight_layout()
        fig.savefig(out / "boundary.png", dpi=110)
        plt.close(fig)
        paths.append(out / "boundary.png")
    return paths
