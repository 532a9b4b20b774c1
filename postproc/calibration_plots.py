"""Figures of a calibration (reads records only): shear curves, dilation, Mohr-Coulomb envelope,
oedometer loops and the calibration path.

  /usr/bin/python3 postproc/calibration_plots.py calibration/runs/no-rolling [--out DIR]

The final trial is the last row of history.csv; its folder holds the shear_<S>Pa and
oedometer_seed<N> record folders.
"""
import argparse
import json
import math
import sys
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from postproc.records import read_meta  # noqa: E402

TARGET_PHI, TARGET_M = 26.0, 3.07e6


def final_folder(family_dir):
    """Return the folder of the final trial (last 'final' row of history.csv, or the last trial
    with its parameters) and the history."""
    hist = pd.read_csv(Path(family_dir) / "history.csv")
    fin = hist[hist.step == "final"].iloc[-1]
    if isinstance(fin.get("folder"), str):
        return Path(family_dir).parent / fin.folder, hist
    for mat_file in Path(family_dir).glob("*/material.toml"):  # histories written before the folder was logged
        m = tomllib.loads(mat_file.read_text())
        values = (m["contact"]["kn_N_m"], m["contact"]["friction"], m["rolling"]["eta_roll"],
                  m["particles"]["density_kg_m3"])
        if np.allclose(values, (fin.kn_N_m, fin.friction, fin.eta_roll, fin.density_kg_m3), rtol=1e-12, atol=0) \
                and any(mat_file.parent.glob("shear_*Pa")):  # CSV floats are parsed to within an ulp
            return mat_file.parent, hist
    raise FileNotFoundError(f"no run folder with the final parameters in {family_dir}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("family_dir")
    ap.add_argument("--out")
    args = ap.parse_args(argv)
    fam = Path(args.family_dir)
    out = Path(args.out or fam)
    out.mkdir(parents=True, exist_ok=True)
    folder, hist = final_folder(fam)
    shear = sorted(folder.glob("shear_*Pa"), key=lambda p: float(p.name[6:-2]))
    metas = [read_meta(p) for p in shear]
    fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(15, 4))
    for p, m in zip(shear, metas):
        df = pd.read_csv(p / "shear.csv")
        a1.plot(df.shear_disp_mm, df.shear_stress_Pa / 1e3, label=f"{m['normal_stress_Pa'] / 1e3:.0f} kPa")
        a2.plot(df.shear_disp_mm, df.vertical_disp_mm, label=f"{m['normal_stress_Pa'] / 1e3:.0f} kPa")
    a1.set(xlabel="shear displacement (mm)", ylabel="shear stress (kPa)", title="direct shear")
    a2.set(xlabel="shear displacement (mm)", ylabel="vertical displacement (mm, + = dilation)", title="dilation")
    sig = np.array([m["peak_normal_stress_Pa"] for m in metas])
    tau = np.array([m["peak_shear_stress_Pa"] for m in metas])
    res = np.array([m["residual_shear_stress_Pa"] for m in metas])
    phi = math.degrees(math.atan(sig @ tau / (sig @ sig)))
    s = np.linspace(0, sig.max() * 1.1, 10)
    a3.plot(sig / 1e3, tau / 1e3, "o", label="peaks")
    a3.plot(sig / 1e3, res / 1e3, "s", label="residual")
    a3.plot(s / 1e3, s * math.tan(math.radians(phi)) / 1e3, "-", label=f"fit through origin: {phi:.1f} deg")
    a3.plot(s / 1e3, s * math.tan(math.radians(TARGET_PHI)) / 1e3, "k--", label="target 26 deg (corn)")
    a3.set(xlabel="normal stress (kPa)", ylabel="shear stress (kPa)", title="Mohr-Coulomb envelope")
    for a in (a1, a2, a3):
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.savefig(out / "shear.png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 4))
    for p in sorted(folder.glob("oedometer_seed*")):
        m = read_meta(p)
        df = pd.read_csv(p / "oedometer.csv")
        ax.plot(df.axial_strain * 100, df.axial_stress_Pa / 1e3, lw=0.8,
                label=f"{p.name}: M {m['constrained_modulus_Pa'] / 1e6:.2f} MPa")
    ax.set(xlabel="axial strain (%)", ylabel="axial stress (kPa)",
           title=f"oedometer (target M {TARGET_M / 1e6:.2f} MPa, reloading 20-80 kPa)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(out / "oedometer.png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    st = hist[hist.step == "stiffness"]
    axes[0].plot(st.kn_N_m / 1e3, st.M_Pa / 1e6, "o-")
    axes[0].axhline(TARGET_M / 1e6, color="k", ls="--")
    axes[0].set(xlabel="kn (kN/m)", ylabel="M (MPa)", title="calibration path: stiffness")
    fr = hist[hist.step.str.startswith("friction")]
    axes[1].plot(fr.friction, fr.phi_deg, "o", label="peak (fit through origin)")
    axes[1].plot(fr.friction, fr.phi_residual_deg, "s", label="residual")
    axes[1].plot(fr.friction, fr.psi_deg, "^", label="dilatancy")
    axes[1].axhline(TARGET_PHI, color="k", ls="--")
    axes[1].set(xlabel="particle friction", ylabel="angle (deg)", title="calibration path: shear box")
    for a in axes:
        a.grid(alpha=0.3)
    axes[1].legend(fontsize=8)
    fig.savefig(out / "calibration_path.png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    print(json.dumps({"final": str(folder), "phi_origin_deg": phi}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
