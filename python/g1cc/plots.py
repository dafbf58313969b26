"""Viewing layer: plots drawn with matplotlib (headless, Agg)."""

from __future__ import annotations

import os


def plot_convergence(study: dict, path: str | os.PathLike, title: str) -> None:
    """Writes the log-scale error plot of `g1cc.analysis.convergence` (geometry and normal
    errors per level, one line per scheme with its fitted rate), in the style of the paper's
    Fig. 10, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 2, figsize=(9, 3.8), dpi=110)
    ticks = set()
    for axis, kind in zip(axes, ("geometry", "normal")):
        for scheme, errors in study["errors"].items():
            # One point per distinct mesh level: levels whose preparation reaches an earlier
            # level's mesh build the same surface (study["coinciding"]).
            mesh_levels = study.get("mesh_levels", {}).get(scheme, study["levels"])
            keep = [k for k in range(len(mesh_levels)) if k not in study.get("coinciding", {}).get(scheme, [])]
            rate = study["rates"][scheme][kind]
            axis.semilogy([mesh_levels[k] for k in keep], [errors[kind][k] for k in keep], marker="o",
                          label=f"{scheme} (rate {rate:.2f})" if rate == rate else f"{scheme} (one mesh level: no rate)")
            ticks.update(mesh_levels[k] for k in keep)
        axis.set_xlabel("refinement level of the mesh the surface is built on")
        axis.set_ylabel(f"{kind} error (max)")
        axis.set_xticks(sorted(ticks))
        axis.grid(True, which="both", alpha=0.3)
        axis.legend(fontsize=8)
    figure.suptitle(f"distance to the Catmull-Clark limit: {title}")
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
