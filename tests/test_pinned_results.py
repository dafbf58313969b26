"""Results pinned bit for bit: the SHA-256 of the control points of a few surfaces and of the
masks, recorded on 2026-12-17 (commit of this file). Refactoring (issue 13's redesign of the
layers) must keep every bit; a change of results is a decision, made by updating a hash here
with the reason in the commit. Evaluation paths, thread counts and the AVX2 kernels are already
required to give the same bits as the portable code (tests/test_evaluation.py, evaluation.rs),
so these hold on any x86-64 machine."""

import hashlib

import numpy as np
import pytest

import g1cc
from conftest import DATA

SURFACES = {
    # name: (mesh, scheme, strategy) → SHA-256 of the float64 control points, patch after patch
    "carpet-acc3": ("gismo/ev_valence5_carpet.obj", "acc3", "cs-s"),
    "carpet-cs-s": ("gismo/ev_valence5_carpet.obj", "g1", "cs-s"),
    "polycube-ncs-as": ("gismo/polycube.obj", "g1", "ncs-as"),
    "bitorus-cs-as": ("gismo/bitorus.obj", "g1", "cs-as"),
    "cube-creases-cs-s": ("opensubdiv/catmark_cube_creases2.obj", "g1", "cs-s"),
    "xord-boundary-ncs-s": ("opensubdiv/catmark_xord_boundary.obj", "g1", "ncs-s"),
    "spot-cs-s": ("keenan/spot_quadrangulated.obj", "g1", "cs-s"),
}
PINNED = {
    "carpet-acc3": "1a33b9a034c260473ace7c946e036b87bb2ee4818096c2ce044b037b41a72518 320",
    "carpet-cs-s": "67e544d7170e9d46eb9770d7d53da3356ffd678bb091e982f58d64f3fcb1a9b8 420",
    "polycube-ncs-as": "3ad3e58e7ff23ab93e8f32bc9439cf5dcc53c3c91b9d0b00f80d3f591c91f7ae 2352",
    "bitorus-cs-as": "1e4dfc4aa2989514a3f29d1a56deb752d1a65c66b2f7f2c1204a4c74720dc22e 5280",
    "cube-creases-cs-s": "22e26d53b3eeec2d6029c0cd9ac4583f1c17a5b12901b48b322d3374172e4905 384",
    "xord-boundary-ncs-s": "93b301596671faed581cb854e267432b46af345102bc75865fa8f5e50a327a88 1512",
    "spot-cs-s": "54da61833bd2e2e5ad8db6e28089a18815860b68753ecabc7d0539b39f9f5072 54688",
    "masks": "a9f38654f025d2f4891bbb21d83017fb6076c6e678cbb175e709952b02422d75",
}


def digest(array) -> str:
    return hashlib.sha256(np.ascontiguousarray(array, dtype="<f8").tobytes()).hexdigest()


@pytest.mark.parametrize("name", SURFACES)
def test_control_points_keep_every_bit(name):
    import warnings

    path, scheme, strategy = SURFACES[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", g1cc.FeatureApproximationWarning)
        surface = g1cc.build(g1cc.read_mesh(DATA / path), scheme, strategy)
    points, offsets = surface.control_points()
    assert digest(points) + f" {offsets[-1]}" == PINNED[name]


def test_masks_keep_every_bit():
    weights = [g1cc.masks(n, s)[f"b{i}{j}"] for n in (3, 5, 6, 8) for s in ("cs-s", "cs-as", "ncs-s", "ncs-as")
               for i in range(6) for j in range(6)]
    assert digest(np.concatenate(weights)) == PINNED["masks"]
