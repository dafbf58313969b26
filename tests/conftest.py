"""Shared fixtures: the repo's test meshes, the optional `shared/meshes/` collection beside the
checkout (tests that sweep it skip cleanly when it is absent), and generated meshes."""

import json
import os
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).parent / "data"
SHARED_MESHES = Path(os.environ.get("G1CC_SHARED", Path(__file__).resolve().parents[2] / "shared")) / "meshes"


def shared_manifest():
    """Entries of shared/meshes/manifest.json, or [] when shared/ is not there."""
    path = SHARED_MESHES / "manifest.json"
    return json.loads(path.read_text()) if path.exists() else []


@pytest.fixture
def expected_stats():
    return json.loads((DATA / "expected_stats.json").read_text())


def torus_arrays(m: int, n: int, major: float = 3.0, minor: float = 1.0, seed: int | None = None):
    """A regular quad torus: vertex (i, j) is row i*n + j; face (i, j) is
    ((i, j), (i+1, j), (i+1, j+1), (i, j+1)), oriented outward. Optional jitter."""
    i, j = np.meshgrid(np.arange(m), np.arange(n), indexing="ij")
    phi, theta = 2 * np.pi * i / m, 2 * np.pi * j / n
    rho = major + minor * np.cos(theta)
    vertices = np.stack([rho * np.cos(phi), rho * np.sin(phi), minor * np.sin(theta)], axis=-1).reshape(-1, 3)
    if seed is not None:
        vertices = vertices + np.random.default_rng(seed).normal(scale=0.05, size=vertices.shape)
    index = lambda a, b: (a % m) * n + (b % n)  # noqa: E731
    faces = np.stack([index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)], axis=-1).reshape(-1, 4)
    return vertices, faces
