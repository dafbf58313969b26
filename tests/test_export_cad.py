"""STEP and IGES export read back by a real, independent reader: OpenCascade (the
package, installed for the tests only). The file loads, the shape is valid, it has one face per
patch (with no warning in OpenCascade's check lists), the shell is sewn (only the mesh's boundary edges are free), every face evaluates to our
surface, and OpenCascade's own normals agree across every shared edge to 1e-9 rad for G1
surfaces (and visibly do not for ACC3)."""

import re

import numpy as np
import pytest

import g1cc
from conftest import DATA, require_module, side_uv

OCP = require_module("OCP")
from OCP.BRep import BRep_Tool  # noqa: E402
from OCP.BRepCheck import BRepCheck_Analyzer  # noqa: E402
from OCP.gp import gp_Pnt, gp_Vec  # noqa: E402
from OCP.IFSelect import IFSelect_RetDone  # noqa: E402
from OCP.ShapeAnalysis import ShapeAnalysis_FreeBounds  # noqa: E402
from OCP.STEPControl import STEPControl_Reader  # noqa: E402
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_SOLID  # noqa: E402
from OCP.TopExp import TopExp_Explorer  # noqa: E402
from OCP.TopoDS import TopoDS  # noqa: E402


def shapes(shape, kind):
    explorer, found = TopExp_Explorer(shape, kind), []
    while explorer.More():
        found.append(explorer.Current())
        explorer.Next()
    return found


def read_step(path):
    """The shape of a STEP file, checking that reading and transferring it raised no warning
    and no failure (OpenCascade's check lists are empty)."""
    reader = STEPControl_Reader()
    assert reader.ReadFile(str(path)) == IFSelect_RetDone
    assert reader.WS().ModelCheckList(False).IsEmpty(False), "warnings or failures while reading"
    assert reader.TransferRoots() >= 1
    assert reader.WS().LastRunCheckList().IsEmpty(False), "warnings or failures while transferring"
    return reader.OneShape()


def read_sewn_shell(path, surface, closed):
    """The shape of a STEP file of `surface`: valid, one face per patch, a solid when `closed`."""
    shape = read_step(path)
    assert BRepCheck_Analyzer(shape).IsValid()
    assert len(shapes(shape, TopAbs_FACE)) == surface.patch_count
    assert (len(shapes(shape, TopAbs_SOLID)) == 1) == closed
    return shape


def free_edge_count(shape):
    """Edges of `shape` that only one face uses (OpenCascade's free bounds)."""
    free = ShapeAnalysis_FreeBounds(shape)
    return sum(len(shapes(w, TopAbs_EDGE)) for w in (free.GetClosedWires(), free.GetOpenWires()))


def lopsided(mesh):
    """A copy stretched differently along x, y and z, so that a u/v swap would show."""
    return g1cc.Mesh(mesh.vertices * np.array([1.0, 2.7, 0.45]) + np.array([0.3, -1.0, 2.0]), mesh.faces)


def occ_surfaces(shape, surface):
    """OpenCascade's surfaces, matched to our patches by their centre points."""
    return occ_surfaces_scaled(shape, surface, 1.0)


def occ_surfaces_scaled(shape, surface, scale):
    """OpenCascade's surfaces, matched to our patches by their centre points times `scale`."""
    faces = [TopoDS.Face(f) for f in shapes(shape, TopAbs_FACE)]
    geometry = [BRep_Tool.Surface_s(f) for f in faces]
    centres = scale * surface.evaluate(np.arange(surface.patch_count), np.full(surface.patch_count, 0.5),
                                       np.full(surface.patch_count, 0.5))["P"]
    matched = [None] * surface.patch_count
    for g in geometry:
        p = g.Value(0.5, 0.5)
        k = int(np.argmin(np.linalg.norm(centres - [p.X(), p.Y(), p.Z()], axis=1)))
        assert matched[k] is None, "two faces with the same centre"
        matched[k] = g
    return matched


def occ_normal(geometry, u, v):
    p, du, dv = gp_Pnt(), gp_Vec(), gp_Vec()
    geometry.D1(u, v, p, du, dv)
    n = du.Crossed(dv)
    n.Normalize()
    return np.array([n.X(), n.Y(), n.Z()])


@pytest.mark.parametrize("name, closed", [("gismo/polycube.obj", True), ("opensubdiv/catmark_xord_boundary.obj", False),
                                          ("keenan/spot_quadrangulated.obj", True)])
def test_step_files_open_as_sewn_valid_g1_shells(tmp_path, name, closed):
    surface = g1cc.build(lopsided(g1cc.read_mesh(DATA / name)), "g1")
    path = tmp_path / "surface.step"
    surface.save(path)
    shape = read_sewn_shell(path, surface, closed)
    assert free_edge_count(shape) == surface.mesh.info()["boundary_edges"]
    geometry = occ_surfaces(shape, surface)
    rng = np.random.default_rng(5)
    for k in range(surface.patch_count):
        u, v = 0.05 + 0.9 * rng.random(2)
        p = geometry[k].Value(u, v)
        ours = surface.evaluate([k], [u], [v])["P"][0]
        assert np.linalg.norm(np.array([p.X(), p.Y(), p.Z()]) - ours) <= 1e-12 * max(1, np.abs(ours).max())
    assert occ_edge_angle(surface, geometry) <= 1e-9


def occ_edge_angle(surface, geometry, samples=5):
    """Largest angle between OpenCascade's normals of the two faces at points of shared edges."""
    adjacency, worst = surface.adjacency, 0.0
    for p, s in zip(*np.nonzero(adjacency["neighbor"] >= 0)):
        q, qs, flip = adjacency["neighbor"][p, s], adjacency["neighbor_side"][p, s], adjacency["reversed"][p, s]
        for t in np.linspace(0.05, 0.95, samples):
            a = occ_normal(geometry[p], *(float(x) for x in side_uv(s, t)))
            b = occ_normal(geometry[q], *(float(x) for x in side_uv(qs, 1 - t if flip else t)))
            worst = max(worst, 2 * np.arcsin(min(1.0, np.linalg.norm(a - b) / 2)))
    return worst


def test_acc3_step_shows_the_normal_jump(tmp_path):
    mesh = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "polycube.obj"), "g1").mesh
    surface = g1cc.build(mesh, "acc3")
    path = tmp_path / "acc3.stp"
    surface.save(path, schema="ap242")
    shape = read_step(path)
    assert BRepCheck_Analyzer(shape).IsValid()
    assert occ_edge_angle(surface, occ_surfaces(shape, surface)) > 1e-3
    assert "AP242_MANAGED_MODEL_BASED_3D_ENGINEERING_MIM_LF" in path.read_text()


@pytest.mark.parametrize("unit, millimetres", [("mm", 1.0), ("cm", 10.0), ("m", 1000.0), ("in", 25.4)])
def test_step_units_scale_the_geometry_opencascade_reads(tmp_path, unit, millimetres):
    # OpenCascade works in millimetres: it scales what the file's unit says.
    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), "g1")
    path = tmp_path / f"{unit}.step"
    surface.save(path, unit=unit)
    shape = read_step(path)
    geometry = occ_surfaces_scaled(shape, surface, millimetres)
    for k in (0, surface.patch_count - 1):
        corner = geometry[k].Value(0.0, 0.0)
        np.testing.assert_allclose([corner.X(), corner.Y(), corner.Z()], millimetres * surface.control_net(k)[0, 0],
                                   rtol=1e-12, atol=1e-12 * millimetres)


def test_every_real_has_a_point_and_a_capital_e(tmp_path):
    surface = g1cc.build(g1cc.read_mesh(DATA / "gismo" / "ev_valence5_carpet.obj"), "g1")
    path = tmp_path / "carpet.step"
    surface.save(path)
    text = path.read_text()
    data = text[text.index("DATA;"):]
    numbers = re.findall(r"CARTESIAN_POINT\('',\(([^)]*)\)\)", data)
    reals = [x for group in numbers for x in group.split(",")]
    assert len(reals) > 1000
    assert all(re.fullmatch(r"-?\d+\.\d*E-?\d+", x) for x in reals), [x for x in reals if "E" not in x][:5]
    assert text.startswith("ISO-10303-21;") and text.rstrip().endswith("END-ISO-10303-21;")
    with pytest.raises(ValueError, match="STEP schema"):
        surface.save(tmp_path / "x.step", schema="ap203")


@pytest.mark.parametrize("suffix", [".igs", ".iges"])
def test_iges_files_hold_one_exact_surface_per_patch(tmp_path, suffix):
    from OCP.IGESControl import IGESControl_Reader

    surface = g1cc.build(lopsided(g1cc.read_mesh(DATA / "opensubdiv" / "catmark_xord_boundary.obj")), "g1")
    path = tmp_path / f"surface{suffix}"
    surface.save(path)
    lines = path.read_text().splitlines()
    assert all(len(line) == 80 for line in lines) and lines[-1][72] == "T"
    reader = IGESControl_Reader()
    assert reader.ReadFile(str(path)) == IFSelect_RetDone
    reader.TransferRoots()
    shape = reader.OneShape()
    assert len(shapes(shape, TopAbs_FACE)) == surface.patch_count
    geometry = occ_surfaces(shape, surface)
    for k in range(surface.patch_count):
        assert geometry[k].UDegree() == geometry[k].VDegree() == surface.degrees[k]
        for u, v in ((0.2, 0.7), (0.9, 0.15)):
            p = geometry[k].Value(u, v)
            ours = surface.evaluate([k], [u], [v])["P"][0]
            assert np.linalg.norm(np.array([p.X(), p.Y(), p.Z()]) - ours) <= 1e-12 * max(1, np.abs(ours).max())
    assert occ_edge_angle(surface, geometry) <= 1e-9


@pytest.mark.parametrize("name, closed", [("opensubdiv/catmark_cube_creases2.obj", True),
                                          ("opensubdiv/catmark_inf_crease0.obj", False),
                                          ("opensubdiv/catmark_hole_test2.obj", False)])
def test_creased_step_files_stay_one_sewn_shell(tmp_path, name, closed):
    """The patches are cut along creases, the STEP shell is not: both sides of a crease share
    its edge, so the free edges are the prepared mesh's boundary and the rims of its holes."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", g1cc.FeatureApproximationWarning)
        surface = g1cc.build(g1cc.read_mesh(DATA / name), "g1")
    assert surface.preparation["features"]["cut_edges"] + surface.preparation["features"]["hole_faces"] > 0
    path = tmp_path / "creased.step"
    surface.save(path)
    shape = read_sewn_shell(path, surface, closed)
    rims = surface.mesh.info()["boundary_edges"] - 2 * surface.preparation["features"]["cut_edges"]
    assert free_edge_count(shape) == rims and (rims == 0) == closed
