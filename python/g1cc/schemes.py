"""Schemes layer in Python: the per-valence masks of ACC3, ACC5 and the paper's G1 strategies.

A mask is a weight vector over the 2N+8 stencil of patch 1 around a vertex of valence N: first
the one-ring in the paper's order `[v, e_1..e_N, f_1..f_N]`, then the 7 outer vertices at patch
grid positions (3,0), (3,1), (3,2), (3,3), (2,3), (1,3), (0,3) (`docs/conventions.md`).
"""

from __future__ import annotations

from g1cc import _core
from g1cc.errors import UsageError

# From the core, which parses them: the paper's four G1 strategies, and the two mask families
# the construction starts from.
STRATEGIES = tuple(_core.STRATEGIES)  # ("cs-s", "cs-as", "ncs-s", "ncs-as")
BASELINES = tuple(_core.BASELINES)  # ("acc3", "acc5")


def masks(valence: int, strategy: str = "cs-s", theta: float | None = None) -> dict:
    """The masks of patch 1 around a vertex of valence N ≥ 3: a dict with one (2N+8,) float
    array per Bézier point, keyed "b00".."b55" ("b00".."b33" for strategy="acc3"), and "labels"
    naming the stencil vertices. strategy: "cs-s" (default), "cs-as", "ncs-s", "ncs-as", or
    "acc3" / "acc5" for the baselines; theta overrides the strategy's split parameter θ of
    eq. (31) (any value but -1; float("inf") keeps M21 from ACC5). valence=4 gives the regular
    (uniform B-spline) masks. `masks(6)["b10"][:13]` is Example 1 of the paper."""
    if strategy not in STRATEGIES + BASELINES:
        raise UsageError(f"unknown strategy {strategy!r}; use one of {', '.join(STRATEGIES + BASELINES)}")
    if theta is not None and strategy in BASELINES:
        raise UsageError(f"theta applies to the G1 strategies, not to {strategy}")
    array, labels = _core.patch_masks(valence, strategy, theta)
    size = array.shape[0]
    result = {f"b{i}{j}": array[i, j] for i in range(size) for j in range(size)}
    result["labels"] = labels
    return result
