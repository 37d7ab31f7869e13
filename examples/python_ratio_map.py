# %% [markdown]
# # A ratio map with `active_suspension`
# Sweep ISO 8608 classes x speeds at theta = 1 (the true hydraulic scale) and plot the
# active/passive RMS body acceleration as a map. Cells run as a script too:
# `.venv/bin/python examples/python_ratio_map.py [--dask] [--duration 5]`.

# %%
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import active_suspension as asp  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("--dask", action="store_true", help="on a LocalCluster of 2 workers")
parser.add_argument("--duration", type=float, default=5.0, help="seconds per run")
parser.add_argument("--out", default="out/python-ratio-map.png")
args = parser.parse_args()

grid = {"classes": ["A", "B", "C", "D", "E"], "speeds": [10, 15, 20, 25, 30], "thetas": [1.0]}

# %% the sweep: local threads, or a Dask cluster
if __name__ == "__main__":
    if args.dask:
        from dask.distributed import Client, LocalCluster

        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster, \
                Client(cluster) as client:
            table = asp.sweep(grid, duration=args.duration, client=client)
    else:
        table = asp.sweep(grid, duration=args.duration)
    print(table[["class", "speed_m_s", "rms_acc_active", "rms_acc_passive", "rms_acc_ratio"]])

    # %% the map: class x speed, coloured by the ratio
    ratio = table.pivot(index="class", columns="speed_m_s", values="rms_acc_ratio")
    fig, ax = plt.subplots(figsize=(7, 4.5))
    image = ax.imshow(ratio.values, cmap="viridis_r", aspect="auto", origin="lower")
    ax.set_xticks(range(len(ratio.columns)), [f"{v:g}" for v in ratio.columns])
    ax.set_yticks(range(len(ratio.index)), list(ratio.index))
    for i in range(ratio.shape[0]):
        for j in range(ratio.shape[1]):
            ax.text(j, i, f"{ratio.values[i, j]:.2f}", ha="center", va="center", color="w")
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("ISO 8608 class")
    ax.set_title(f"RMS body acceleration, active / passive ({args.duration:g} s runs, theta = 1)")
    fig.colorbar(image, label="ratio")
    import os

    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    fig.savefig(args.out, dpi=120, bbox_inches="tight")
    print(f"written: {args.out}")
