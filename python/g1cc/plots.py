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
    for axis, kind in zip(axes, ("geometry", "normal")):
        for scheme, errors in study["errors"].items():
            axis.semilogy(study["levels"], errors[kind], marker="o",
                          label=f"{scheme} (rate {study['rates'][scheme][kind]:.2f})")
        axis.set_xlabel("refinement level")
        axis.set_ylabel(f"{kind} error (max)")
        axis.set_xticks(study["levels"])
        axis.grid(True, which="both", alpha=0.3)
        axis.legend(fontsize=8)
    figure.suptitle(f"distance to the Catmull-Clark limit: {title}")
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
