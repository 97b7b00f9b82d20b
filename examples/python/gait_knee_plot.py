"""Analyse a C3D walk and plot the knee angle and moment over the gait cycle (mean +- SD per side).

    python3 examples/python/gait_knee_plot.py [TRIAL.c3d] [--mass KG] [-o knee.png]

Without a trial it analyses the walk that ships with hdm (CMU 02_01, 70 kg).
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import hdm

HERE = pathlib.Path(__file__).resolve().parent
DEFAULT_TRIAL = HERE.parents[1] / "data" / "trials" / "cmu-02_01-walk.c3d"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("trial", nargs="?", default=str(DEFAULT_TRIAL), help="a walk (.c3d, .trc)")
    parser.add_argument("--mass", type=float, default=70.0, help="body mass (kg)")
    parser.add_argument("-o", "--out", default="knee.png", help="the PNG to write")
    args = parser.parse_args()

    result = hdm.analyze(hdm.read(args.trial), mass_kg=args.mass)
    st = result.summary["spatiotemporal"]["both"]
    print(f"{result.summary['strides']} strides, speed {st['speed_m_s']['mean']:.2f} m/s")

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    colours = {"left": "tab:red", "right": "tab:blue"}
    for ax, quantity, label in [
        (axes[0], "knee_flexion_angle", "knee flexion (deg)"),
        (axes[1], "knee_flexion_moment", "knee flexion moment (N m/kg)"),
    ]:
        for side, colour in colours.items():
            curve = result.gait_cycle(quantity, side)
            if curve is None:
                continue
            ax.plot(curve["percent"], curve["mean"], color=colour, label=f"{side} (n = {max(curve['n'])})")
            ax.fill_between(curve["percent"], curve["mean"] - curve["sd"], curve["mean"] + curve["sd"], color=colour, alpha=0.2)
        ax.set_xlabel("gait cycle (%)")
        ax.set_ylabel(label)
        ax.set_xlim(0, 100)
        ax.axhline(0, color="grey", lw=0.5)
        ax.legend()
    fig.suptitle(f"{pathlib.Path(args.trial).name}: hdm {hdm.__version__}, support {result.summary['support']}")
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
