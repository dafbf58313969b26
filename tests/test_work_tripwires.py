"""Performance tripwires that are not timings: a public call about one patch must not do work
in proportion to the whole surface (the defect of the first round: `control_net(k)` rebuilt
every net on each call). Two counts, neither depending on the machine's speed or load:
- the core's work counter, Bézier nets computed by calls made on this thread
  (`_core._nets_computed_on_this_thread`, bulk computations counted on the thread that asks);
- the process's minor page faults (first touches of fresh memory, counted by the kernel): a
  call about one patch must touch none. (Only as an upper bound: memory the process freed
  earlier is reused without faults, so a count can miss work, never invent it.)
The surface: a 40 000-patch torus with four extraordinary vertices."""

import resource

import numpy as np
import pytest

import g1cc
from g1cc import _core
from conftest import torus_arrays


def torus_with_two_evs(seed):
    """A 100×100 quad torus with one grid edge rotated inside its two quads' hexagon: two
    vertices of valence 3 and two of valence 5. The G1 build prepares it (one step): 40 000
    patches, biquintic ones around the four EVs."""
    vertices, faces = torus_arrays(100, 100, seed=seed)
    faces = faces.copy()
    # Faces 0 = (v00, v10, v11, v01) and 100 = (v10, v20, v21, v11) share the edge v10–v11;
    # their hexagon (v00, v10, v20, v21, v11, v01) is split along v20–v01 instead.
    v00, v10, v11, v01 = faces[0]
    _, v20, v21, _ = faces[100]
    faces[0], faces[100] = [v00, v10, v20, v01], [v20, v21, v11, v01]
    return g1cc.Mesh(vertices, faces)


def work(call, repeat=10):
    """(nets computed, page faults) of `repeat` calls, after one call left out."""
    call()
    nets = _core._nets_computed_on_this_thread()
    faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(repeat):
        call()
    return (_core._nets_computed_on_this_thread() - nets, resource.getrusage(resource.RUSAGE_SELF).ru_minflt - faults)


@pytest.fixture(scope="module")
def large_surface():
    surface = g1cc.build(torus_with_two_evs(1), "g1")
    assert surface.patch_count == 40_000 and (surface.degrees == 5).sum() == 16
    return surface


ONE_PATCH_CALLS = {
    # name: (call, nets each call may compute: its patch's, where it is not a B-spline patch)
    "control_net(k)": lambda s, k: s.control_net(k),
    "evaluate one point, derivatives=2": lambda s, k: s.evaluate([k], [0.3], [0.4], derivatives=2),
    "evaluate 100 points of one patch": lambda s, k: s.evaluate(np.full(100, k), np.linspace(0, 1, 100), np.full(100, 0.5)),
    "normals one point": lambda s, k: s.normals([k], [0.3], [0.4]),
    "curvatures one point": lambda s, k: s.curvatures([k], [0.3], [0.4]),
    "evaluate_grid(4, patches=[k])": lambda s, k: s.evaluate_grid(4, patches=[k], derivatives=1),
    "normals_grid(4, patches=[k])": lambda s, k: s.normals_grid(4, patches=[k]),
    "curvatures_grid(4, patches=[k])": lambda s, k: s.curvatures_grid(4, patches=[k]),
    "patch_count and degrees": lambda s, k: (s.patch_count, s.degrees[k]),
}


@pytest.mark.parametrize("name", ONE_PATCH_CALLS)
def test_a_call_about_one_patch_computes_at_most_its_own_net(large_surface, name):
    call = ONE_PATCH_CALLS[name]
    biquintic = int(np.argmax(large_surface.degrees == 5))
    for k in (biquintic, large_surface.patch_count // 2):  # a patch at an EV, and one far away
        nets, faults = work(lambda: call(large_surface, k))
        assert nets <= 10, (name, k, nets)  # one net a call at most
        assert faults <= 40, (name, k, faults)


def test_the_counts_see_whole_surface_work():
    # The references: every net at once (650k control points here), the work control_net(k)
    # used to do on each call, counted once (then kept); and a net computed alone.
    surface = g1cc.build(torus_with_two_evs(2), "g1")
    nets = _core._nets_computed_on_this_thread()
    surface.control_points()
    assert _core._nets_computed_on_this_thread() - nets == surface.patch_count
    fresh = g1cc.build(torus_with_two_evs(3), "g1")
    biquintic = int(np.argmax(fresh.degrees == 5))
    assert work(lambda: fresh.control_net(biquintic), repeat=5)[0] == 5
    # After control_points the nets are kept: control_net reads them.
    assert work(lambda: surface.control_net(biquintic), repeat=5)[0] == 0
