#!/usr/bin/env python3
"""Oblique impact (Walayat et al. 2023, section 4.2, Table 2, Fig. 6): ours against theory.

usage: compare.py LOG [--png DIR] [--no-strict]

LOG is the log.lammps of in.oblique_impact. The script reads the run parameters the deck prints
("oblique-impact: theta ... speed ... aim ...") and the thermo table, and computes the
non-dimensional normal force F_n/F_max and tangential force F_t/(mu F_max) against t/t_c, where
F_max and t_c are the Hertz values of the sphere on a flat elastic half-space (doc/theory.md 3.12).
It compares them with two references that it integrates itself (no LAMMPS involved):

  half-space  the sphere on a rigid flat with the plugin's contact law (Hertz normal force,
              Mindlin no-slip tangential spring F_t = -K_t D_t, Coulomb cap, E*, G* of the
              pair): the Hertz-Mindlin theory of the case (the kind of DEM result of Fig. 6)
  lattice     the same law against the PD wall's top points held fixed (spheres of radius dx/2
              on the simple cubic lattice): what the discretised wall gives if it were rigid;
              ours minus lattice is the compliance of the PD wall

and prints quantity | reference | ours | difference | verdict with the tolerances of
published.json. Exits 1 when a checked quantity fails (unless --no-strict). --png DIR writes
oblique_impact_forces.png (cf. Fig. 6a, b) and oblique_impact_motion.png.
Only the standard library, numpy and matplotlib (Agg) are used.
"""
import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "tools"))     # the repository's tools/: the pdem package
from pdem.logs import Log  # noqa: E402

C_TC = 2.9432751843247  # t_c = C D_max / v: 2 sqrt(pi) Gamma(7/5) / Gamma(9/10) (Johnson 1985, 11.1)


# ---------------------------------------------------------------------------------------------
# Reading the log
# ---------------------------------------------------------------------------------------------

def read_log(path):
    """(params, columns): the deck's printed run parameters and the last thermo table as arrays."""
    log = Log.read(path)
    params = log.tagged("oblique-impact:")
    if params is None:
        sys.exit(f"compare: {path} has no 'oblique-impact:' line (not a log of in.oblique_impact?)")
    table = log.last_table()    # a log cut short: what there is of its table
    if not table:
        sys.exit(f"compare: no thermo table in {path}")
    a = np.array(table.rows)
    cols = {n: a[:, k] for k, n in enumerate(table.columns)}
    missing = [n for n in ("Time", "vx", "vz", "fx", "fz", "omegay") if n not in cols]
    if missing:
        sys.exit(f"compare: the thermo table of {path} lacks the columns {missing}")
    return params, cols


# ---------------------------------------------------------------------------------------------
# Theory
# ---------------------------------------------------------------------------------------------

def materials(pub):
    s, w = pub["table2"]["particle"], pub["table2"]["wall"]
    E_star = 1.0 / ((1 - s["nu"] ** 2) / s["E_Pa"] + (1 - w["nu"] ** 2) / w["E_Pa"])
    G_star = 1.0 / ((2 - s["nu"]) / s["G_Pa"] + (2 - w["nu"]) / w["G_Pa"])
    return E_star, G_star, s["rho_kg_m3"]


def hertz(m, E_star, R_star, v_n):
    """Closed-form elastic Hertz impact (doc/theory.md 3.12): D_max, F_max, t_c."""
    D_max = (15 * m * v_n ** 2 / (16 * E_star * math.sqrt(R_star))) ** 0.4
    F_max = 4.0 / 3.0 * E_star * math.sqrt(R_star) * D_max ** 1.5
    return D_max, F_max, C_TC * D_max / v_n


def integrate_reference(kind, R, m, E_star, G_star, mu, v_t0, v_n0, dx, aim, t_c):
    """Sphere against a rigid flat (kind 'half-space') or the fixed top PD points ('lattice'),
    with the contact law of pair pdem/hertz/mindlin (doc/theory.md section 3; src/laws/hertz_mindlin.h
    restated in numpy): velocity-Verlet as fix nve/sphere, dt = t_c/4000.

    Returns a dict of arrays: t (from first touch), Fx, Fz (force on the sphere), vx, vz, wy."""
    r = 0.5 * dx
    I = 0.4 * m * R * R
    if kind == "half-space":
        # flat z = 0; the sphere starts touching it
        pts = None
        x = np.array([0.0, 0.0, R])
    else:
        # top layer z = 0 around the aim point, radius r points on the simple cubic lattice
        off = 0.5 if aim == "saddle" else 0.0
        g = np.arange(-3, 4) + off
        # the points within reach: a sphere this close to the wall touches only those
        pts = np.array([[i * dx, j * dx, 0.0] for i in g for j in g if math.hypot(i, j) * dx < 0.5 * R])
        lat = math.sqrt(2 * (off * dx) ** 2)
        x = np.array([0.0, 0.0, math.sqrt((R + r) ** 2 - lat ** 2)])
    v = np.array([v_t0, 0.0, -v_n0])
    w = np.zeros(3)
    n_pts = 1 if pts is None else len(pts)
    hist = np.zeros((n_pts, 3))
    touching = np.zeros(n_pts, dtype=bool)
    dt = t_c / 4000.0

    def forces(x, v, w, advance):
        F = np.zeros(3)
        T = np.zeros(3)
        if pts is None:
            normals = np.array([[0.0, 0.0, 1.0]])
            D = np.array([R - x[2]])
            Rs = R
        else:
            d = x[None, :] - pts
            dist = np.linalg.norm(d, axis=1)
            D = R + r - dist
            normals = d / dist[:, None]
            Rs = R * r / (R + r)
        for k in range(n_pts):
            if D[k] <= 0.0:
                touching[k] = False
                hist[k] = 0.0
                continue
            touching[k] = True
            n = normals[k]
            a = R - 0.5 * D[k]
            Fn = 4.0 / 3.0 * E_star * math.sqrt(Rs) * D[k] ** 1.5
            v_rel = v - np.cross(a * w, n)
            v_t = v_rel - np.dot(v_rel, n) * n
            h = hist[k].copy()
            h2 = np.dot(h, h)
            if h2 > 0.0:  # keep the spring in the current tangent plane, same length
                t = h - np.dot(h, n) * n
                t2 = np.dot(t, t)
                h = t * math.sqrt(h2 / t2) if t2 > 0.0 else np.zeros(3)
            h = h + v_t * dt
            Kt = 8.0 * G_star * math.sqrt(Rs * D[k])
            Ft = -Kt * h
            lim = mu * Fn
            f2 = np.dot(Ft, Ft)
            if f2 > lim * lim:
                Ft *= lim / math.sqrt(f2)
                h = -Ft / Kt
            if advance:
                hist[k] = h
            F += Fn * n + Ft
            T += -a * np.cross(n, Ft)
        return F, T

    out = {k: [] for k in ("t", "Fx", "Fz", "vx", "vz", "wy")}
    F, T = np.zeros(3), np.zeros(3)
    t = 0.0
    started = False
    for _ in range(int(6 * 4000)):
        v = v + 0.5 * dt * F / m
        w = w + 0.5 * dt * T / I
        x = x + dt * v
        F, T = forces(x, v, w, True)
        v = v + 0.5 * dt * F / m
        w = w + 0.5 * dt * T / I
        t += dt
        on = touching.any()
        started = started or on
        for key, val in (("t", t), ("Fx", F[0]), ("Fz", F[2]), ("vx", v[0]), ("vz", v[2]), ("wy", w[1])):
            out[key].append(val)
        if started and not on:
            break
    return {k: np.array(val) for k, val in out.items()}


# ---------------------------------------------------------------------------------------------
# Features of a force history (the same code for ours and for the references)
# ---------------------------------------------------------------------------------------------

def features(t, Fx, Fz, vx, vz, wy, F_max, t_c, mu, R, v_t0, v_n0, tsign):
    on = np.nonzero(Fz > 0.0)[0]
    if len(on) == 0:
        return None
    k0, k1 = on[0], on[-1]
    # contact interval: from the last sample before the first touch to the first after the last
    t0 = t[k0 - 1] if k0 > 0 else t[k0]
    t1 = t[k1 + 1] if k1 + 1 < len(t) else t[k1]
    sl = slice(max(k0 - 1, 0), min(k1 + 2, len(t)))
    tt = (t[sl] - t0) / t_c
    fn = Fz[sl] / F_max
    ft = -tsign * Fx[sl] / (mu * F_max)  # positive: opposing the incoming tangential motion
    strong = Fz[sl] > 0.05 * Fz[sl].max()
    ratio = np.abs(Fx[sl][strong]) / (mu * Fz[sl][strong])
    # reversal: a negative lobe after the positive peak, deeper than 5% of that peak (so that
    # round-off around F_t = 0 at the end of a sliding contact does not count); its time is the
    # first zero crossing after the peak
    kpk = int(np.argmax(ft))
    rev = None
    if ft[kpk:].min() < -0.05 * ft[kpk]:
        for k in range(kpk, len(ft) - 1):
            if ft[k] > 0.0 >= ft[k + 1]:
                rev = tt[k] + (tt[k + 1] - tt[k]) * ft[k] / (ft[k] - ft[k + 1])
                break
    # shape of the normal force on its own scales (peak, duration) against the Hertz shape
    dur = (t1 - t0) / t_c
    f = {
        "Fn_peak": float(fn.max()),
        "duration": float(dur),
        "Ft_peak": float(ft.max()),
        "Ft_min": float(ft.min()),
        "reversal": rev,
        "coulomb_ratio_max": float(ratio.max()) if len(ratio) else 0.0,
        "e_n": float(vz[min(k1 + 1, len(vz) - 1)] / v_n0),
        "vt_out": float(tsign * vx[min(k1 + 1, len(vx) - 1)] / v_t0) if v_t0 else 0.0,
        "spin_out": float(tsign * wy[min(k1 + 1, len(wy) - 1)] * R / v_t0) if v_t0 else 0.0,
        "ended": k1 + 1 < len(t),
        "curve": (tt, fn, ft),
    }
    return f


def hertz_shape(s):
    """F/F_max of the elastic Hertz impact at s = t/t_c in [0, 1]. With xi = D/D_max and
    tau = t v / D_max the impact is xi'' = -(5/4) xi^{3/2}, xi(0) = 0, xi'(0) = 1 (energy:
    xi'^2 = 1 - xi^{5/2}); integrated here by RK4 to the return to xi = 0 at tau = 2.9433."""
    if not hasattr(hertz_shape, "table"):
        h = 1e-4
        y = np.array([0.0, 1.0])
        f = lambda y: np.array([y[1], -1.25 * max(y[0], 0.0) ** 1.5])
        taus, xis = [0.0], [0.0]
        while True:
            k1 = f(y); k2 = f(y + 0.5 * h * k1); k3 = f(y + 0.5 * h * k2); k4 = f(y + h * k3)
            y = y + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            if y[0] <= 0.0:
                # linear interpolation of the end
                tau_end = taus[-1] + h * xis[-1] / (xis[-1] - y[0])
                taus.append(tau_end); xis.append(0.0)
                break
            taus.append(taus[-1] + h); xis.append(y[0])
        hertz_shape.table = (np.array(taus) / taus[-1], np.array(xis) ** 1.5, taus[-1])
    ss, ff, _ = hertz_shape.table
    s = np.asarray(s, dtype=float)
    return np.where((s >= 0.0) & (s <= 1.0), np.interp(s, ss, ff), 0.0)


def shape_deviation(curve, duration):
    tt, fn, _ = curve
    s = tt / duration
    inside = (s >= 0.0) & (s <= 1.0)
    return float(np.max(np.abs(fn[inside] / fn.max() - hertz_shape(s[inside]))))


# ---------------------------------------------------------------------------------------------

def plot(ours, refs, outdir, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    styles = {"half-space": ("k", "-", "Hertz-Mindlin, rigid half-space"),
              "lattice": ("tab:blue", "--", "same law, rigid lattice of PD points")}
    for name, f in refs.items():
        c, ls, lab = styles[name]
        tt, fn, ft = f["curve"]
        axes[0].plot(tt, fn, color=c, ls=ls, label=lab)
        axes[1].plot(tt, ft, color=c, ls=ls, label=lab)
    tt, fn, ft = ours["curve"]
    axes[0].plot(tt, fn, "o", ms=2.5, color="tab:red", label="ours (PD wall)")
    axes[1].plot(tt, ft, "o", ms=2.5, color="tab:red", label="ours (PD wall)")
    axes[0].set_ylabel("normal force  F_n / F_max")
    axes[1].set_ylabel("tangential force  F_t / (mu F_max)")
    for ax, tag in zip(axes, "ab"):
        ax.set_xlabel("time  t / t_c")
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.grid(alpha=0.3)
        ax.set_title(f"({tag})")
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    png1 = Path(outdir) / "oblique_impact_forces.png"
    fig.savefig(png1, dpi=110)
    plt.close(fig)
    return png1


def plot_motion(t, cols, t_c, outdir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4))
    s = t / t_c
    axes[0].plot(s, cols["vx"]); axes[0].set_ylabel("sphere v_x (m/s)")
    axes[1].plot(s, cols["vz"]); axes[1].set_ylabel("sphere v_z (m/s)")
    axes[2].plot(s, cols["omegay"]); axes[2].set_ylabel("sphere omega_y (rad/s)")
    for ax in axes:
        ax.set_xlabel("time  t / t_c (from the start of the run)")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    png = Path(outdir) / "oblique_impact_motion.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png


def fmt(v):
    if v is None:
        return "none"
    if isinstance(v, bool):
        return "yes" if v else "no"
    return f"{v:.4g}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log")
    ap.add_argument("--png", help="folder for the plots")
    ap.add_argument("--no-strict", action="store_true", help="exit 0 even if a check fails")
    args = ap.parse_args()
    pub = json.loads((HERE / "published.json").read_text())
    params, cols = read_log(args.log)
    theta = float(params["theta"]); speed = float(params["speed"]); R = float(params["R"])
    mu = float(params["mu"]); dx = float(params["dx"]); aim = params.get("aim", "saddle")
    E_star, G_star, rho = materials(pub)
    m = rho * 4.0 / 3.0 * math.pi * R ** 3
    v_n0 = speed * math.cos(math.radians(theta))
    v_t0 = speed * math.sin(math.radians(theta))
    D_max, F_max, t_c = hertz(m, E_star, R, v_n0)
    kappa = 4.0 * G_star / E_star  # K_t / K_n of the Hertz-Mindlin contact
    psi = kappa * math.tan(math.radians(theta)) / mu

    t = cols["Time"]
    tsign = 1.0 if v_t0 >= 0 else -1.0
    ours = features(t, cols["fx"], cols["fz"], cols["vx"], cols["vz"], cols["omegay"],
                    F_max, t_c, mu, R, v_t0, v_n0, tsign)
    if ours is None:
        sys.exit("compare: the sphere never touched the wall (no contact force in the log)")
    refs = {}
    for kind in ("half-space", "lattice"):
        r = integrate_reference(kind, R, m, E_star, G_star, mu, v_t0, v_n0, dx, aim, t_c)
        refs[kind] = features(r["t"], r["Fx"], r["Fz"], r["vx"], r["vz"], r["wy"], F_max, t_c, mu, R,
                              v_t0, v_n0, tsign)
    ours["shape_dev"] = shape_deviation(ours["curve"], ours["duration"])
    for f in refs.values():
        f["shape_dev"] = shape_deviation(f["curve"], f["duration"])
    s = np.linspace(0, 1, 2001)
    sine_gap = float(np.max(np.abs(hertz_shape(s) - np.sin(np.pi * s))))
    ours["reverses"] = ours["reversal"] is not None
    for f in refs.values():
        f["reverses"] = f["reversal"] is not None

    print(f"== Oblique impact (Walayat et al. 2023, sec. 4.2): theta = {theta:g} deg from the wall normal, "
          f"{speed:g} m/s, aim {aim} ==")
    print(f"v_n = {v_n0:.4g} m/s, v_t = {v_t0:.4g} m/s; E* = {E_star / 1e9:.4g} GPa, G* = {G_star / 1e9:.4g} GPa, "
          f"m = {m:.4g} kg; Hertz: D_max = {D_max * 1e6:.4g} um, F_max = {F_max:.4g} N, t_c = {t_c * 1e6:.4g} us")
    print(f"kappa = K_t/K_n = 4 G*/E* = {kappa:.4g}; psi = kappa tan(theta)/mu = {psi:.4g}; "
          f"rigid-body gross sliding throughout needs tan(theta) >= 7 mu = {7 * mu:.4g} (tan(theta) = "
          f"{math.tan(math.radians(theta)):.4g})")
    print()
    hdr = f"{'quantity':<44}{'reference':>12}{'ref. value':>12}{'ours':>11}{'difference':>12}  verdict"
    print(hdr)
    print("-" * len(hdr))
    failed = 0
    checks = pub["checks_by_interpretation"]["theta_%g" % theta] if ("theta_%g" % theta) in pub["checks_by_interpretation"] else None
    if checks is None:
        print(f"(no checks in published.json for theta = {theta:g}; showing the table only)")
        checks = pub["checks_by_interpretation"]["theta_5"]
    derived = {"sine_gap": sine_gap}
    for c in checks:
        q = c["quantity"]
        ours_v = ours[q]
        if c["reference"] == "value":
            ref_v = c["value"]
            ref_name = "theory"
        elif c["reference"] == "fraction_of_sine_gap":
            ref_v = 0.0
            ref_name = "Hertz shape"
        else:
            ref_v = refs[c["reference"]][q]
            ref_name = c["reference"]
        kind = c["kind"]
        if kind == "bool":
            ok = bool(ours_v) == bool(ref_v)
            diff = "same" if ok else "differs"
        elif ours_v is None or ref_v is None:
            ok, diff = False, "n/a"
        elif kind == "relative":
            d = ours_v / ref_v - 1.0
            ok = abs(d) <= c.get("tolerance", math.inf)
            diff = f"{100 * d:+.1f}%"
        elif kind == "absolute":
            d = ours_v - ref_v
            ok = abs(d) <= c.get("tolerance", math.inf)
            diff = f"{d:+.3f}"
        elif kind == "at_most":
            d = ours_v - ref_v
            ok = ours_v <= ref_v * (1.0 + c.get("tolerance", math.inf))
            diff = f"{d:+.3f}"
        elif kind == "shape":
            tol = c.get("tolerance", math.inf) * derived["sine_gap"]
            ok = ours_v <= tol
            diff = f"<= {tol:.3f}?"
        else:
            ok, diff = True, ""
        verdict = "info" if not c.get("checked", True) else ("PASS" if ok else "FAIL")
        failed += verdict == "FAIL"
        print(f"{c['label']:<44}{ref_name:>12}{fmt(ref_v):>12}{fmt(ours_v):>11}{diff:>12}  {verdict}")
    print()
    print("references side by side (t in units of t_c, forces in F_max and mu F_max):")
    keys = [("Fn_peak", "Fn peak"), ("duration", "duration"), ("shape_dev", "shape dev."),
            ("Ft_peak", "Ft peak"), ("Ft_min", "Ft min"), ("reversal", "reversal t"),
            ("coulomb_ratio_max", "|Ft|/mu Fn"), ("e_n", "e_n"), ("vt_out", "vt out/in"),
            ("spin_out", "w R/vt in")]
    for part in (keys[:5], keys[5:]):
        print(f"{'':<12}" + "".join(f"{lab:>12}" for _, lab in part))
        for name, f in list(refs.items()) + [("ours", ours)]:
            print(f"{name:<12}" + "".join(f"{fmt(f[k]):>12}" for k, _ in part))
    hs = refs["half-space"]
    print(f"Fig. 6b (paper, axis tick labels only): tangential force axis from -0.6 to 0.8, both signs; "
          f"ours spans [{ours['Ft_min']:.3g}, {ours['Ft_peak']:.3g}], the half-space reference "
          f"[{hs['Ft_min']:.3g}, {hs['Ft_peak']:.3g}]")
    if not ours["ended"]:
        print("note: the contact had not ended at the end of the log (run longer: -var tmax)")
        failed += 1
    print()
    print(f"tolerances and their reasons: published.json ('checks_by_interpretation'); sources: {pub['source']}")
    if args.png:
        title = (f"Oblique impact, theta = {theta:g} deg from the normal, {speed:g} m/s "
                 f"(cf. Walayat et al. 2023, Fig. 6)")
        print(f"plot: {plot(ours, refs, args.png, title)}")
        print(f"plot: {plot_motion(t, cols, t_c, args.png)}")
    print("RESULT: " + ("FAIL" if failed else "PASS") + f" ({failed} failed)")
    return 1 if (failed and not args.no_strict) else 0


if __name__ == "__main__":
    sys.exit(main())
