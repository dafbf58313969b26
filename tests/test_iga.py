"""Isogeometric analysis on built surfaces (`g1cc.iga`): the basis is C1 on G1 surfaces and
reproduces constants and coordinates; the matrices are symmetric, (semi)definite with the
right null spaces, and equal G+Smo's own assembly over our multipatch and S; the solvers
converge at the rates measured in docs/iga.md (two or three levels here; the full study is
docs/make_iga_results.py)."""

import numpy as np
import pytest

import g1cc
from conftest import DATA, SHARED_MESHES, require_module, shared_manifest, side_uv, torus_arrays
from g1cc import iga

# The manufactured solution of the planar problems: u = sin(2x + 0.3) cos(1.5y).
SOLUTION = iga.SineSolution()
exact, exact_gradient, exact_hessian = SOLUTION.value, SOLUTION.gradient, SOLUTION.hessian


def flattened(name, zero=2):
    mesh = g1cc.read_mesh(DATA / name)
    vertices = mesh.vertices.copy()
    vertices[:, zero] = 0.0
    return g1cc.Mesh(vertices, mesh.faces)


def surfaces():
    """(name, surface): interior EVs of valence 3, 5, 6, boundary EVs of valence 4-7, a closed
    genus-2 surface and a closed genus-0 one, G1 and ACC3."""
    meshes = {
        "carpet3": g1cc.read_mesh(DATA / "gismo/ev_valence3_carpet.obj"),
        "carpet5-flat": flattened("gismo/ev_valence5_carpet.obj"),
        "carpet6": g1cc.read_mesh(DATA / "gismo/ev_valence6_carpet.obj"),
        "xord_boundary-flat": flattened("opensubdiv/catmark_xord_boundary.obj", zero=1),
        "bitorus": g1cc.read_mesh(DATA / "gismo/bitorus.obj"),
    }
    return [(f"{name} {scheme}", g1cc.build(mesh, scheme, boundary="edge-and-corner")) for name, mesh in meshes.items()
            for scheme in ("g1", "acc3")]


SURFACES = surfaces()


def gradient_jump(surface, coefficients, samples=7):
    """Largest jump of the surface gradient across interior patch sides, relative to the
    largest gradient, from `iga.evaluate` on both sides."""
    adjacency = surface.adjacency
    patch, side = np.nonzero(adjacency["neighbor"] >= 0)
    other, other_side = adjacency["neighbor"][patch, side], adjacency["neighbor_side"][patch, side]
    t = np.linspace(0, 1, samples)[1:-1]
    tt = np.tile(t, patch.size)
    u, v = side_uv(np.repeat(side, t.size), tt)
    reversed_ = np.repeat(adjacency["reversed"][patch, side], t.size)
    qu, qv = side_uv(np.repeat(other_side, t.size), np.where(reversed_, 1 - tt, tt))
    ours = iga.evaluate(surface, coefficients, np.repeat(patch, t.size), u, v)["gradient"]
    theirs = iga.evaluate(surface, coefficients, np.repeat(other, t.size), qu, qv)["gradient"]
    largest = max(np.abs(ours).max(), np.abs(theirs).max())
    return np.linalg.norm(ours - theirs, axis=1).max() / largest


@pytest.mark.parametrize("name, surface", SURFACES, ids=[n for n, _ in SURFACES])
def test_basis_functions_are_c1_on_g1_surfaces_only(name, surface):
    n = iga.dimension(surface)
    rng = np.random.default_rng(5)
    jumps = [gradient_jump(surface, rng.standard_normal(n)) for _ in range(2)]
    jumps += [gradient_jump(surface, np.eye(n)[w]) for w in (0, n // 3, n - 1)]
    if name.endswith("g1"):
        assert max(jumps) <= 1e-10, f"gradient jump {max(jumps):.2e}"
    else:
        assert max(jumps) >= 1e-4, f"ACC3 gradient jump only {max(jumps):.2e}"


def shared_meshes_with_evs():
    """Small shared meshes with EVs (at most 400 faces, quads or not), for the C1 sweep."""
    return [entry["file"] for entry in shared_manifest()
            if entry["stats"]["faces"] <= 400 and entry["stats"]["interior_evs"] + entry["stats"]["boundary_evs"] > 0]


@pytest.mark.skipif(not SHARED_MESHES.exists(), reason="shared meshes not present")
@pytest.mark.filterwarnings("ignore::g1cc.IgnoredTagsWarning")
def test_basis_is_c1_on_every_small_shared_mesh():
    checked = 0
    for name in shared_meshes_with_evs():
        try:
            # Creases dropped on purpose: across a crease the basis is C0 by design.
            mesh = g1cc.read_mesh(SHARED_MESHES / name).without_features()
            surface = g1cc.build(mesh, "g1", boundary="edge-and-corner", strict=True)
        except g1cc.MeshError:
            continue  # refused (valence 2 with strict, non-manifold, ...): no basis to test
        coefficients = np.random.default_rng(checked).standard_normal(iga.dimension(surface))
        assert gradient_jump(surface, coefficients, samples=5) <= 1e-10, name
        checked += 1
    assert checked >= 40, checked


@pytest.mark.parametrize("name, surface", SURFACES, ids=[n for n, _ in SURFACES])
def test_matrices_are_symmetric_and_definite_with_the_right_null_spaces(name, surface):
    forms = iga.matrices(surface)
    mass, stiffness, bilaplacian = forms["mass"], forms["stiffness"], forms["bilaplacian"]
    n = iga.dimension(surface)
    for form in forms.values():
        assert (form != form.T).nnz == 0  # symmetric to the bit (the upper triangle mirrored)
    ones = np.ones(n)
    area = iga.gauss_rule(surface).weights.sum()
    assert ones @ mass @ ones == pytest.approx(area, rel=1e-13)
    assert np.abs(stiffness @ ones).max() <= 1e-12 * abs(stiffness).max()
    assert np.abs(bilaplacian @ ones).max() <= 1e-12 * abs(bilaplacian).max()
    eigenvalues = {key: np.linalg.eigvalsh(form.toarray()) for key, form in forms.items()}
    assert eigenvalues["mass"][0] > 1e-8 * eigenvalues["mass"][-1], "mass matrix is positive definite"
    # Stiffness: positive semidefinite with the constants on each component as null space.
    components = surface.prepared.info()["components"]
    stiffness_values = eigenvalues["stiffness"] / eigenvalues["stiffness"][-1]
    assert stiffness_values[0] >= -1e-13 and np.abs(stiffness_values[:components]).max() <= 1e-12
    assert stiffness_values[components] > 1e-6
    assert eigenvalues["bilaplacian"][0] >= -1e-12 * eigenvalues["bilaplacian"][-1]


def test_basis_is_the_smoothing_matrix_and_reproduces_the_geometry():
    surface = g1cc.build(g1cc.read_mesh(DATA / "opensubdiv/catmark_cube_creases2.obj"), "g1")
    points, _ = surface.control_points()
    basis = iga.basis(surface)
    assert basis.shape == (points.shape[0], surface.prepared.vertex_count)
    np.testing.assert_allclose(basis @ surface.prepared.vertices, points, atol=1e-14 * np.abs(points).max())
    np.testing.assert_allclose(basis.sum(axis=1), 1.0, atol=1e-14)
    rule = iga.gauss_rule(surface)
    for c in range(3):
        values = iga.evaluate(surface, surface.prepared.vertices[:, c], rule.patch_ids, rule.u, rule.v)["value"]
        np.testing.assert_allclose(values, rule.points[:, c], atol=1e-13)


def test_linear_functions_in_the_plane_are_reproduced_with_zero_second_derivatives():
    surface = g1cc.build(flattened("gismo/ev_valence5_carpet.obj"), "g1")
    x, y, _ = surface.prepared.vertices.T
    rule = iga.gauss_rule(surface)
    f = iga.evaluate(surface, 0.4 * x - 2.0 * y + 1.0, rule.patch_ids, rule.u, rule.v)
    np.testing.assert_allclose(f["value"], 0.4 * rule.points[:, 0] - 2.0 * rule.points[:, 1] + 1.0, atol=1e-13)
    np.testing.assert_allclose(f["gradient"], np.tile([0.4, -2.0, 0.0], (len(rule), 1)), atol=1e-12)
    assert np.abs(f["hessian"]).max() <= 1e-10 and np.abs(f["laplacian"]).max() <= 1e-10


def test_load_vector_of_one_is_the_mass_row_sums_and_basis_at_points_matches_evaluate():
    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo/ev_valence6_carpet.obj"), "g1")
    mass = iga.mass_matrix(surface)
    np.testing.assert_allclose(iga.load_vector(surface, lambda x, y, z: 1.0), mass.sum(axis=1), atol=1e-14)
    rng = np.random.default_rng(2)
    ids, u, v = rng.integers(0, surface.patch_count, 50), rng.random(50), rng.random(50)
    c = rng.standard_normal(iga.dimension(surface))
    rows = iga.basis_at(surface, ids, u, v, gradients=True)
    f = iga.evaluate(surface, c, ids, u, v)
    np.testing.assert_allclose(rows["value"] @ c, f["value"], atol=1e-13)
    np.testing.assert_allclose(np.stack([rows[k] @ c for k in ("dx", "dy", "dz")], axis=1), f["gradient"], atol=1e-12)


def levels_of(valence, scheme, levels, solve):
    """Errors (L2, H1, H2) of `solve(surface, domain)` on the planar EV domain, per level."""
    mesh, inner = iga.planar_ev_domain(valence, 2)
    rows = []
    for level in range(levels):
        surface = g1cc.build(mesh.subdivide(level) if level else mesh, scheme, boundary="edge-and-corner")
        domain = iga.domain_of_faces(surface, inner, level)
        e = iga.errors(surface, solve(surface, domain), exact, exact_gradient, exact_hessian, domain=domain)
        rows.append([e["L2"], e["H1"], e["H2"]])
    return np.array(rows)


def rates(errors):
    return np.log2(errors[:-1] / errors[1:])


def biharmonic(surface, domain):
    return iga.solve_biharmonic(surface, SOLUTION.bilaplacian, exact, SOLUTION.normal_derivative, domain=domain)


def poisson(surface, domain):
    return iga.solve_poisson(surface, lambda x, y, z: -SOLUTION.laplacian(x, y, z), exact, domain=domain)


def test_biharmonic_on_a_regular_grid_converges_at_the_optimal_bicubic_rates():
    last = rates(levels_of(4, "g1", 4, biharmonic))[-1]
    np.testing.assert_allclose(last, [4, 3, 2], atol=0.05)


def test_poisson_on_a_regular_grid_converges_at_the_optimal_bicubic_rates():
    last = rates(levels_of(4, "g1", 4, poisson))[-1]
    np.testing.assert_allclose(last, [4, 3, 2], atol=0.05)


def test_biharmonic_near_an_ev_g1_converges_where_acc3_stalls():
    g1 = levels_of(5, "g1", 4, biharmonic)
    acc3 = levels_of(5, "acc3", 4, biharmonic)
    # Measured (docs/iga.md): at level 3, G1 errors 1.2e-5 / 3.4e-4 / 1.8e-2, rates 3.0 / 2.4 / 1.6;
    # ACC3 4.2e-4 / 1.9e-3 / 3.4e-2 with rates 1.7 / 1.6 / 1.2.
    assert np.all(rates(g1)[-1] >= [2.8, 2.3, 1.5])
    assert np.all(g1[-1] <= [2e-5, 4e-4, 2e-2])
    assert np.all(acc3[-1] >= 10 * g1[-1][:1]) and rates(acc3)[-1][0] <= 2.0


def test_laplace_beltrami_spectrum_has_a_simple_zero_with_a_constant_eigenvector_per_component():
    vertices, faces = torus_arrays(8, 6)
    torus = g1cc.build(g1cc.Mesh(vertices, faces), "g1")
    values, vectors = iga.laplace_beltrami_eigenpairs(torus, 6)
    assert abs(values[0]) <= 1e-10 and values[1] > 0.05
    np.testing.assert_allclose(vectors[:, 0] / vectors[:, 0].mean(), 1.0, atol=1e-9)
    mass = iga.mass_matrix(torus)
    np.testing.assert_allclose(vectors.T @ mass @ vectors, np.eye(6), atol=1e-9)
    # Two separate cubes: zero twice, each eigenvector constant on each component.
    cube = g1cc.read_mesh(DATA / "opensubdiv/catmark_cube_creases1.obj").without_features()
    two = g1cc.Mesh(np.vstack([cube.vertices, cube.vertices + 5]), np.vstack([cube.faces, cube.faces + cube.vertex_count]))
    values, vectors = iga.laplace_beltrami_eigenpairs(g1cc.build(two, "g1"), 3)
    assert np.all(np.abs(values[:2]) <= 1e-10) and values[2] > 0.1


def test_spot_eigenvalues_settle_under_refinement():
    spot = g1cc.read_mesh(DATA / "keenan/spot_quadrangulated.obj")
    coarse = iga.laplace_beltrami_eigenpairs(g1cc.build(spot, "g1"), 6)[0]
    fine = iga.laplace_beltrami_eigenpairs(g1cc.build(spot.subdivide(1), "g1"), 6)[0]
    # Measured: λ1..λ5 = 1.61477, 4.74353, 6.86612, 8.39242, 11.0506, changing by ≤ 4e-5 relative.
    np.testing.assert_allclose(fine[1:], coarse[1:], rtol=1e-4)
    np.testing.assert_allclose(coarse[1], 1.61477, rtol=1e-5)


def test_gismo_assembles_the_same_matrices_over_our_multipatch_and_s():
    require_module("pygismo")
    for valence in (4, 5):
        mesh, _ = iga.planar_ev_domain(valence, 2)
        surface = g1cc.build(mesh, "g1", boundary="edge-and-corner")
        theirs = iga.gismo_matrices(surface, extra_points=16)
        ours = iga.matrices(surface, ["mass", "bilaplacian"], quadrature=20)
        for name in ("mass", "bilaplacian"):
            assert abs(theirs[name] - ours[name]).max() <= 1e-13 * abs(ours[name]).max(), (valence, name)
        # With G+Smo's default rule (degree + 1 points) against ours of 4 and 6 points: the
        # bicubic patches are affine maps, integrated exactly by both; the biquintic ones not.
        default = iga.gismo_matrices(surface)
        assert abs(default["mass"] - ours["mass"]).max() <= 1e-6 * abs(ours["mass"]).max()


def test_singular_corners_are_found_and_warned_of():
    mesh, inner = iga.planar_ev_domain(5, 2)
    edge_only = g1cc.build(mesh, "g1")
    assert iga.singular_corners(edge_only).size == 5  # the five one-face corners of the outer ring
    with pytest.warns(g1cc.SingularCornerWarning, match="5 patches have parallel tangents"):
        iga.stiffness_matrix(edge_only)
    assert iga.singular_corners(edge_only, iga.domain_of_faces(edge_only, inner)).size == 0
    assert iga.singular_corners(g1cc.build(mesh, "g1", boundary="edge-and-corner")).size == 0


def test_bad_arguments_are_clear_errors():
    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo/ev_valence3_carpet.obj"), "g1")
    n = iga.dimension(surface)
    with pytest.raises(ValueError, match=f"coefficients has {n - 1} entries, but the surface has {n}"):
        iga.evaluate(surface, np.zeros(n - 1), [0], [0.5], [0.5])
    with pytest.raises(IndexError, match="point 1: patch id 99 is out of range"):
        iga.evaluate(surface, np.zeros(n), [0, 99], [0.5, 0.5], [0.5, 0.5])
    with pytest.raises(ValueError, match=r"not in \[0, 1\]"):
        iga.basis_at(surface, [0], [1.5], [0.5])
    with pytest.raises(IndexError, match="domain: patch id 12 is out of range"):
        iga.mass_matrix(surface, domain=[0, 12])
    with pytest.raises(ValueError, match="1 to 64 points per direction, not 0"):
        iga.mass_matrix(surface, quadrature=0)
    with pytest.raises(ValueError, match="unknown operator"):
        iga.matrices(surface, ["mass", "curl"])
    with pytest.raises(ValueError, match="not finite at 1"):
        iga.load_vector(surface, lambda x, y, z: np.where(x == x.max(), np.nan, 1.0))
    closed = g1cc.build(g1cc.Mesh(*torus_arrays(6, 4)), "g1")
    with pytest.raises(ValueError, match="no boundary"):
        iga.solve_poisson(closed, lambda x, y, z: 1.0, lambda x, y, z: 0.0)


def test_assembly_is_the_same_bits_for_any_thread_count(monkeypatch):
    import subprocess
    import sys

    script = ("import g1cc, numpy as np; from g1cc import iga;"
              f"s = g1cc.build(g1cc.read_mesh({str(DATA / 'keenan/spot_quadrangulated.obj')!r}), 'g1');"
              "m = iga.matrices(s); import hashlib;"
              "print(hashlib.sha256(b''.join(m[k].data.tobytes() for k in m)).hexdigest())")
    digests = {threads: subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                                       env={**__import__("os").environ, "RAYON_NUM_THREADS": str(threads)}).stdout
               for threads in (1, 2, 5)}
    assert len(set(digests.values())) == 1, digests


def test_boundary_rule_and_constraint_on_the_square():
    # Valence 4: the domain is the square [-1, 1]², its boundary exactly straight (the ghost
    # ring keeps B-spline patches up to it).
    mesh, inner = iga.planar_ev_domain(4, 2)
    surface = g1cc.build(mesh, "g1", boundary="edge-and-corner")
    domain = iga.domain_of_faces(surface, inner)
    rule = iga.boundary_quadrature(surface, 4, domain=domain)
    assert isinstance(rule, iga.Quadrature) and len(rule) == 16 * 4
    assert rule.weights.sum() == pytest.approx(8.0, rel=1e-14)
    x, y, _ = rule.points.T
    on_side = np.isclose(np.abs(x), 1, atol=1e-14) | np.isclose(np.abs(y), 1, atol=1e-14)
    assert on_side.all()
    outward = np.where(np.isclose(np.abs(x), 1, atol=1e-14)[:, None], np.sign(x)[:, None] * [1, 0, 0], np.sign(y)[:, None] * [0, 1, 0])
    np.testing.assert_allclose(rule.conormals, outward, atol=1e-14)
    # Data a linear function carries exactly: the constraint reproduces it on the boundary, and
    # leaves free the combinations that vanish there (three rows of functions meet the boundary
    # of a domain inside a mesh; value and normal derivative fix two).
    g = lambda x, y, z: 0.5 * x - y + 2  # noqa: E731
    dg = lambda x, y, z, n: n @ np.array([0.5, -1.0, 0.0])  # noqa: E731
    constraint = iga.boundary_constraint(surface, g, dg, points=4, domain=domain)
    assert isinstance(constraint, iga.BoundaryConstraint)
    k = constraint.columns.shape[1]
    assert 0 < k < constraint.indices.size
    np.testing.assert_allclose(constraint.columns.T @ constraint.columns, np.eye(k), atol=1e-13)
    c = np.zeros(iga.dimension(surface))
    c[constraint.indices] = constraint.particular
    trace = iga.evaluate(surface, c, rule.patch_ids, rule.u, rule.v)
    np.testing.assert_allclose(trace["value"], g(x, y, 0), atol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", trace["gradient"], rule.conormals), dg(x, y, 0, rule.conormals), atol=1e-11)
    # Every free direction vanishes on the boundary, with its normal derivative.
    free = np.zeros((iga.dimension(surface), constraint.columns.shape[1]))
    free[constraint.indices] = constraint.columns
    for k in range(0, free.shape[1], 7):
        f = iga.evaluate(surface, free[:, k], rule.patch_ids, rule.u, rule.v)
        assert np.abs(f["value"]).max() <= 1e-12
        assert np.abs(np.einsum("ij,ij->i", f["gradient"], rule.conormals)).max() <= 1e-11


def test_each_matrix_alone_is_the_one_assembled_with_the_others():
    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo/ev_valence5_carpet.obj"), "g1", boundary="edge-and-corner")
    together = iga.matrices(surface)
    alone = {"mass": iga.mass_matrix(surface), "stiffness": iga.stiffness_matrix(surface),
             "bilaplacian": iga.bilaplacian_matrix(surface)}
    for name in iga.OPERATORS:
        assert (together[name] != alone[name]).nnz == 0, name


def test_the_manufactured_solution_has_the_derivatives_it_claims():
    solution = iga.SineSolution(a=1.3, b=0.2, c=0.7)
    rng = np.random.default_rng(4)
    x, y = rng.random(20), rng.random(20)
    z = np.zeros(20)
    h = 1e-5
    dx = lambda f: (f(x + h, y, z) - f(x - h, y, z)) / (2 * h)  # noqa: E731
    dy = lambda f: (f(x, y + h, z) - f(x, y - h, z)) / (2 * h)  # noqa: E731
    np.testing.assert_allclose(solution.gradient(x, y, z)[:, :2], np.stack([dx(solution.value), dy(solution.value)], 1), atol=1e-9)
    hessian = solution.hessian(x, y, z)
    gx = lambda x, y, z: solution.gradient(x, y, z)[:, 0]  # noqa: E731
    gy = lambda x, y, z: solution.gradient(x, y, z)[:, 1]  # noqa: E731
    np.testing.assert_allclose(hessian[:, :2, :2], np.stack([np.stack([dx(gx), dy(gx)], 1), np.stack([dx(gy), dy(gy)], 1)], 1), atol=1e-8)
    np.testing.assert_allclose(solution.laplacian(x, y, z), hessian[:, 0, 0] + hessian[:, 1, 1], atol=1e-14)
    second = lambda f, d: (f(x + d[0], y + d[1], z) - 2 * f(x, y, z) + f(x - d[0], y - d[1], z)) / 1e-6  # noqa: E731
    bilaplacian = second(solution.laplacian, (1e-3, 0)) + second(solution.laplacian, (0, 1e-3))
    np.testing.assert_allclose(solution.bilaplacian(x, y, z), bilaplacian, rtol=1e-5, atol=1e-6)
    conormals = np.tile([0.6, 0.8, 0.0], (20, 1))
    np.testing.assert_allclose(solution.normal_derivative(x, y, z, conormals), 0.6 * dx(solution.value) + 0.8 * dy(solution.value), atol=1e-9)


def test_results_the_machine_cannot_hold_are_refused_before_any_allocation():
    # A million patches at 64×64 Gauss points: 4.1e9 points, some 400 GB.
    surface = g1cc.build(g1cc.Mesh(*torus_arrays(1000, 1000)), "acc3")
    with pytest.raises(MemoryError, match=r"a Gauss rule at 4096000000 points would need \d+\.\d GiB, but this machine has"):
        iga.gauss_rule(surface, 64)
