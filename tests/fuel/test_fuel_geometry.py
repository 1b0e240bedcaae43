"""Tank geometry, the fuel plane and exact mass properties against independent values:
closed forms of boxes and prisms, Tonon's published tetrahedron, the trimesh library
(used only here) on random convex tanks, the point-cloud method of Figure 6.7."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from scipy.spatial import ConvexHull

from fmus.common.mass_properties import MassProperties, combine, cuboid, transformed
from fmus.fuel import fuel_plane, polyhedron, tetrahedra
from fmus.fuel.polyhedron import TankGeometryError

G = 9.80665


def level(pitch=0.0, roll=0.0):
    """Specific force of steady 1 g flight at this attitude (body axes)."""
    return (G * math.sin(pitch), -G * math.cos(pitch) * math.sin(roll),
            -G * math.cos(pitch) * math.cos(roll))


def as_array(mp: MassProperties) -> np.ndarray:
    return np.array([float(v) for v in mp])


# ------------------------------------------------------------------ closed forms
def test_box_volume_cg_and_inertia_at_all_fills_level():
    tank = polyhedron.box("b", (1.0, -2.0, 0.5), (3.0, 2.0, 0.8))
    full = tetrahedra.polyhedron(tank.vertices, tank.faces)
    np.testing.assert_allclose(as_array(full), as_array(cuboid(4.8, 1.0, -2.0, 0.5, 3.0, 2.0, 0.8)),
                               rtol=1e-12, atol=1e-12)
    for fill in (0.05, 0.3, 0.5, 0.99):
        depth = 0.8 * fill
        expected = cuboid(800.0 * 4.8 * fill, 1.0, -2.0, 0.9 - 0.5 * depth, 3.0, 2.0, depth)
        mp, height = fuel_plane.fuel_mass_properties(tank, fuel_plane.up_direction(level()),
                                                     4.8 * fill, 800.0)
        # the fuel sits on the floor z = 0.9 (z down): surface at z = 0.9 - depth
        assert height == pytest.approx(-(0.9 - depth), abs=1e-12)
        np.testing.assert_allclose(as_array(mp), as_array(expected), rtol=1e-10, atol=1e-9)


def right_triangle_prism(mass, legs_x, legs_z, width, corner):
    """Uniform prism of width ``width`` (y) over the right triangle with the right angle
    at ``corner`` (x, z) and legs ``legs_x``, ``legs_z`` (signed): centroid at a third of
    the legs; second moments of the triangle about its centroid a^3 b / 36, a b^3 / 36 and
    product -a^2 b^2 / 72 (signed legs), per unit area times mass / area."""
    a, b = legs_x, legs_z
    area = 0.5 * abs(a * b)
    x, z = corner[0] + a / 3.0, corner[1] + b / 3.0
    sxx = mass * (a * a / 18.0)           # integral of dx^2 dm over the triangle
    szz = mass * (b * b / 18.0)
    sxz = -mass * a * b / 36.0
    syy = mass * width ** 2 / 12.0
    assert area > 0.0
    return MassProperties(mass, x, 0.0, z, syy + szz, sxx + szz, sxx + syy, 0.0, sxz, 0.0)


def test_box_tilted_in_pitch_is_a_block_plus_a_triangular_prism():
    # box 4 m (x) by 2 m (y) by 1 m (z), half full, 5 deg nose up: the surface meets both
    # end walls (4 tan 5deg = 0.35 m < 0.5 m), so the section is a rectangle of depth
    # 0.5 - 0.175 under a right triangle of legs 4 and 0.35 deeper at the rear (x = -2).
    tank = polyhedron.box("b", (0.0, 0.0, 0.0), (4.0, 2.0, 1.0))
    theta = math.radians(5.0)
    rho = 790.0
    mp, _ = fuel_plane.fuel_mass_properties(tank, fuel_plane.up_direction(level(theta)), 4.0, rho)
    rise = 4.0 * math.tan(theta)
    h1 = 0.5 - 0.5 * rise
    block = cuboid(rho * 4.0 * 2.0 * h1, 0.0, 0.0, 0.5 - 0.5 * h1, 4.0, 2.0, h1)
    wedge = right_triangle_prism(rho * 0.5 * 4.0 * rise * 2.0, 4.0, -rise, 2.0, (-2.0, 0.5 - h1))
    expected = combine([block, wedge])
    np.testing.assert_allclose(as_array(mp), as_array(expected), rtol=1e-10, atol=1e-8)
    assert mp.x < 0.0   # nose up: the fuel runs aft


def test_tonon_published_tetrahedron():
    # Tonon (2004), example: density 1; his published figures carry 10 digits, and his
    # volume 1873.233 (printed) is the exact determinant to 2e-8, hence rel 1e-7.
    mp = tetrahedra.tetrahedron((8.33220, -11.86875, 0.93355), (0.75523, 5.00000, 16.37072),
                                (52.61236, 5.00000, -5.38580), (2.00000, 5.00000, 3.00000))
    assert mp.mass == pytest.approx(1873.233, rel=1e-6)
    # the centroid is the vertex mean (6.77), worked by hand
    assert mp.cg == pytest.approx((63.69979 / 4, 3.13125 / 4, 14.91847 / 4), abs=1e-12)
    published = {"ixx": 43520.33257, "iyy": 194711.28938, "izz": 191168.76173,
                 "iyz": 4417.66150, "ixz": -46343.16662, "ixy": 11996.20119}
    for name, value in published.items():
        assert getattr(mp, name) == pytest.approx(value, rel=1e-7), name


def test_vertex_order_does_not_change_a_tetrahedron():
    v = [(0.0, 0.0, 0.0), (1.0, 0.1, 0.2), (0.3, 2.0, -0.1), (0.2, 0.4, 1.5)]
    a = as_array(tetrahedra.tetrahedron(*v))
    b = as_array(tetrahedra.tetrahedron(v[1], v[0], v[2], v[3]))
    np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-15)


# ------------------------------------------------------------------ against trimesh
def random_tank(rng) -> polyhedron.Polyhedron:
    points = rng.normal(size=(30, 3)) * rng.uniform(0.3, 3.0, size=3) + rng.normal(size=3)
    hull = ConvexHull(points)
    planes = [(-row[3] * row[:3], row[:3]) for row in hull.equations]  # n . x + d <= 0
    return polyhedron.from_planes("random", planes)


def trimesh_of(vertices, faces) -> trimesh.Trimesh:
    triangles = [(f[0], f[k], f[k + 1]) for f in faces for k in range(1, len(f) - 1)]
    return trimesh.Trimesh(vertices, triangles, process=False)


@pytest.mark.parametrize("seed", range(12))
def test_random_convex_tank_and_attitude_against_trimesh(seed):
    rng = np.random.default_rng(seed)
    tank = random_tank(rng)
    mesh = trimesh_of(tank.vertices, tank.faces)
    assert mesh.is_watertight and mesh.is_winding_consistent
    up = fuel_plane.up_direction(rng.normal(size=3))
    fill = rng.uniform(0.02, 0.98)
    volume = fill * mesh.volume
    mp, height = fuel_plane.fuel_mass_properties(tank, up, volume, 1.0)
    # trimesh slices its own mesh at the found height (keeping the side the normal points
    # to); the wet part is convex, so its hull closes it (capping needs shapely)
    points = trimesh.intersections.slice_faces_plane(mesh.vertices, mesh.faces, -up, up * height)[0]
    wet = trimesh.convex.convex_hull(points)
    scale = tank.size
    assert wet.volume == pytest.approx(volume, rel=1e-9)
    assert mp.mass == pytest.approx(volume, rel=1e-12)
    np.testing.assert_allclose(mp.cg, wet.center_mass, rtol=0, atol=1e-9 * scale)
    tensor = np.array(mp.tensor())
    # trimesh's moment_inertia is about the centre of mass, off-diagonals -integral(u v)
    np.testing.assert_allclose(tensor, wet.moment_inertia, rtol=0,
                               atol=1e-9 * np.abs(wet.moment_inertia).max())


def test_full_tank_against_trimesh_and_the_hull():
    tank = random_tank(np.random.default_rng(99))
    mesh = trimesh_of(tank.vertices, tank.faces)
    mp = tetrahedra.polyhedron(tank.vertices, tank.faces)
    assert mp.mass == pytest.approx(ConvexHull(tank.vertices).volume, rel=1e-12)
    np.testing.assert_allclose(np.array(mp.tensor()), mesh.moment_inertia, rtol=1e-10,
                               atol=1e-10 * np.abs(mesh.moment_inertia).max())


# ------------------------------------------------------------------ identities
def test_rigid_motion_moves_the_fuel_with_the_tank():
    rng = np.random.default_rng(5)
    tank = random_tank(rng)
    rotation = polyhedron.orientation(0.3, -0.7, 1.1)
    shift = np.array([2.0, -1.0, 0.5])
    moved = tank.moved(rotation, shift)
    force = rng.normal(size=3)
    a, _ = fuel_plane.fuel_mass_properties(tank, fuel_plane.up_direction(force), 0.4 * tetrahedra.polyhedron(tank.vertices, tank.faces).mass, 800.0)
    b, _ = fuel_plane.fuel_mass_properties(moved, fuel_plane.up_direction(rotation @ force),
                                           a.mass / 800.0, 800.0)
    expected = transformed(a, rotation.tolist(), shift.tolist())
    np.testing.assert_allclose(as_array(b), as_array(expected), rtol=1e-9,
                               atol=1e-9 * abs(a.ixx + a.iyy + a.izz))


def test_parallel_axis_theorem_for_the_tetrahedra_sums():
    # second moments about the origin (6.60) equal those about the CG plus m p p (6.64)
    rng = np.random.default_rng(3)
    tank = random_tank(rng)
    volume, first, second = tetrahedra.polyhedron_moments(tank.vertices, tank.faces)
    mp = tetrahedra.from_moments(volume, first / volume, second)
    about_origin = mp.inertia_about(0.0, 0.0, 0.0)
    xx, yy, zz, xy, xz, yz = second
    np.testing.assert_allclose(about_origin, (yy + zz, zz + xx, xx + yy, xy, xz, yz), rtol=1e-12)


def test_frame_transform_of_6_70():
    # J0 about origin 0 = R01 J1 (about origin 1) R10 + J(p0) - R01 J(p1) R10, with the
    # point-mass terms J(p) = m P^T P (6.69)
    mp = MassProperties(3.0, 0.4, -0.2, 0.9, 2.0, 3.0, 4.0, 0.3, -0.1, 0.2)
    rotation = polyhedron.orientation(0.2, 0.5, -0.3)
    origin = np.array([1.0, 2.0, -0.5])
    seen = transformed(mp, rotation.tolist(), origin.tolist())

    def tensor_about(m, point):
        ixx, iyy, izz, ixy, ixz, iyz = m.inertia_about(*point)
        return np.array([[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]])

    def point_mass(m, p):
        p = np.asarray(p)
        return m * (p @ p * np.eye(3) - np.outer(p, p))

    j1 = tensor_about(mp, (0.0, 0.0, 0.0))
    j0 = rotation @ j1 @ rotation.T + point_mass(3.0, seen.cg - origin * 0.0) \
        - rotation @ point_mass(3.0, mp.cg) @ rotation.T
    # about frame 0's origin, for a frame 1 whose origin sits at r01: use the CG offset
    np.testing.assert_allclose(tensor_about(seen, (0.0, 0.0, 0.0)), j0, rtol=1e-12, atol=1e-12)
    assert seen.cg == pytest.approx(tuple(origin + rotation @ np.array(mp.cg)), abs=1e-14)


# ------------------------------------------------------------------ point cloud (Fig. 6.7)
def point_cloud(tank, up, height, spacing, density):
    """The book's point cloud: cell centres of a regular grid inside the tank and below
    the fuel surface, each a cube of the grid spacing."""
    low, high = tank.vertices.min(axis=0), tank.vertices.max(axis=0)
    axes = [np.arange(lo + 0.5 * spacing, hi, spacing) for lo, hi in zip(low, high)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    inside = grid[tank.contains(grid) & (grid @ up <= height)]
    m = density * spacing ** 3
    cg = inside.mean(axis=0)
    d = inside - cg
    own = m * spacing ** 2 / 6.0   # a cube's own moment of inertia
    ixx = m * np.sum(d[:, 1] ** 2 + d[:, 2] ** 2) + own * len(d)
    return MassProperties(m * len(inside), *cg, ixx)


def test_point_cloud_converges_to_the_exact_wing_tank():
    from fmus.fuel.tanks import load_tanks
    tank = load_tanks()["t2r"].shape
    up = fuel_plane.up_direction(level(math.radians(15.0)))
    capacity = tetrahedra.polyhedron(tank.vertices, tank.faces).mass
    exact, height = fuel_plane.fuel_mass_properties(tank, up, 0.5 * capacity, 800.0)
    errors = []
    for spacing in (0.2, 0.1, 0.05):   # Figure 6.7 uses 5 cm points
        cloud = point_cloud(tank, up, height, spacing, 800.0)
        errors.append((abs(cloud.mass / exact.mass - 1.0), np.linalg.norm(np.subtract(cloud.cg, exact.cg)),
                       abs(cloud.ixx / exact.ixx - 1.0)))
    assert errors[-1][0] < 0.02 and errors[-1][1] < 0.01 and errors[-1][2] < 0.02
    assert errors[-1][0] < errors[0][0] and errors[-1][1] < errors[0][1]


# ------------------------------------------------------------------ bad geometry
def test_unbounded_planes_are_refused_naming_the_tank():
    planes = [((0, 0, 0), (-1, 0, 0)), ((1, 0, 0), (1, 0, 0)), ((0, 0, 0), (0, -1, 0)),
              ((0, 1, 0), (0, 1, 0)), ((0, 0, 1), (0, 0, 1))]   # no top
    with pytest.raises(TankGeometryError, match="tank open_top.*unbounded"):
        polyhedron.from_planes("open_top", planes)


def test_empty_planes_are_refused_naming_the_tank():
    planes = [((0, 0, 0), (-1, 0, 0)), ((-1, 0, 0), (1, 0, 0)), ((0, 0, 0), (0, -1, 0)),
              ((0, 1, 0), (0, 1, 0)), ((0, 0, 1), (0, 0, 1)), ((0, 0, 0), (0, 0, -1))]
    with pytest.raises(TankGeometryError, match="tank inside_out.*no volume"):
        polyhedron.from_planes("inside_out", planes)


def test_a_plane_without_a_normal_is_refused():
    with pytest.raises(TankGeometryError, match="tank bad: bounding plane 2"):
        polyhedron.from_planes("bad", [((0, 0, 0), (1, 0, 0))] * 2 + [((0, 0, 0), (0, 0, 0))] * 2)


def test_fill_height_is_monotone_and_brackets_the_tank():
    tank = polyhedron.box("b", (0.0, 0.0, 0.0), (4.0, 2.0, 1.0)).moved(polyhedron.orientation(0.2, 0.4, 0.1))
    up = fuel_plane.up_direction(level(0.3, 0.2))
    heights = [fuel_plane.height_of_volume(tank, up, v) for v in np.linspace(0.0, 8.0, 41)]
    assert np.all(np.diff(heights) > 0.0)
    levels = tank.vertices @ up
    assert heights[0] == levels.min()
    # near the top vertex V = capacity - c (h_max - h)^3: a rounding deficit of the
    # capacity (1e-15 relative) moves the full height by up to about 1e-5 m
    assert levels.max() - 1e-4 <= heights[-1] <= levels.max()


def test_heights_of_many_volumes_hold_those_volumes():
    # the table builder's shared-bracket search against the volume it must reproduce
    tank = random_tank(np.random.default_rng(21))
    up = fuel_plane.up_direction((0.3, -0.2, -1.0))
    capacity = tetrahedra.polyhedron(tank.vertices, tank.faces).mass
    # tiny volumes too: they fall in the lowest bracket (a corner wedge)
    volumes = np.concatenate([[0.0, 1e-6 * capacity, 1e-3 * capacity], np.linspace(0.0, capacity, 17)[1:]])
    volumes = np.concatenate([volumes[:-1], [0.999999 * capacity, capacity]])
    heights = fuel_plane.heights_of_volumes(tank, up, volumes, capacity)
    assert len(heights) == len(volumes)
    # any order: a full volume first does not end the list
    assert fuel_plane.heights_of_volumes(tank, up, [capacity, 0.5 * capacity], capacity)[1] == \
        pytest.approx(fuel_plane.height_of_volume(tank, up, 0.5 * capacity, capacity), abs=1e-12)
    levels = tank.vertices @ up
    assert heights[0] == levels.min() and heights[-1] == levels.max()
    for v, h in zip(volumes[1:-1], heights[1:-1]):
        assert fuel_plane.wet_volume(tank, up, h) == pytest.approx(v, rel=1e-11)
        assert h == pytest.approx(fuel_plane.height_of_volume(tank, up, v, capacity), abs=1e-12)


def test_the_bisection_safeguard_finds_a_root_to_its_tolerance():
    root = fuel_plane._bisect(lambda x: x ** 3 - 2.0, 0.0, 2.0, 1e-12)
    assert root == pytest.approx(2.0 ** (1.0 / 3.0), abs=1e-12)
    # a tolerance never met: it stops when the bracket has no double left inside
    root = fuel_plane._bisect(lambda x: x - 0.1, -2.0 ** 900, 2.0 ** 900, 0.0)
    assert root == pytest.approx(0.1, rel=1e-15)


def test_density_scales_mass_and_inertia_and_small_or_flat_solids():
    v = [(0.0, 0.0, 0.0), (1.0, 0.1, 0.2), (0.3, 2.0, -0.1), (0.2, 0.4, 1.5)]
    unit = as_array(tetrahedra.tetrahedron(*v))
    heavy = as_array(tetrahedra.tetrahedron(*v, density=800.0))
    np.testing.assert_allclose(heavy[[0, 4, 5, 6, 7, 8, 9]], 800.0 * unit[[0, 4, 5, 6, 7, 8, 9]], rtol=1e-13)
    np.testing.assert_allclose(heavy[1:4], unit[1:4], rtol=1e-13)
    small = polyhedron.box("s", (0.0, 0.0, 0.0), (0.5, 0.5, 0.5))
    mp = tetrahedra.polyhedron(small.vertices, small.faces, density=800.0)
    assert mp.mass == pytest.approx(100.0, rel=1e-12)
    assert mp.ixx == pytest.approx(100.0 * 0.5 / 12.0, rel=1e-12)      # m (b^2 + c^2) / 12
    flat = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    with pytest.raises(ValueError, match="volume 0 m3 is not positive"):
        tetrahedra.polyhedron(flat, ((0, 1, 2, 3), (3, 2, 1, 0)))


def test_an_empty_tank_or_a_rounding_residue_is_a_point_at_the_lowest_vertex():
    tank = polyhedron.box("b", (0.0, 0.0, 0.0), (4.0, 2.0, 1.0))
    up = fuel_plane.up_direction(level(0.1, 0.05))
    lowest = tank.vertices[np.argmin(tank.vertices @ up)]
    for volume in (0.0, 1e-300):
        mp, height = fuel_plane.fuel_mass_properties(tank, up, volume, 800.0)
        assert mp.mass == 800.0 * volume
        assert mp.cg == tuple(lowest)
        assert mp[4:] == (0.0,) * 6
        assert height == pytest.approx(float(lowest @ up), abs=1e-12)
    with pytest.raises(ValueError, match="free fall"):
        fuel_plane.up_direction((0.0, 0.0, 0.0))
    assert fuel_plane.wet_moments(tank, up, float(lowest @ up) - 1.0)[0] == 0.0


def test_the_height_search_safeguard_recovers_from_a_bad_cubic(monkeypatch):
    # if the bracket's cubic were solved wrongly, the volume check sends the search to
    # bisection: the height still holds the volume
    tank = random_tank(np.random.default_rng(4))
    up = fuel_plane.up_direction((0.2, 0.1, -1.0))
    capacity = tetrahedra.polyhedron(tank.vertices, tank.faces).mass
    good = fuel_plane.height_of_volume(tank, up, 0.3 * capacity)
    monkeypatch.setattr(fuel_plane, "_solve_monotone_cubic", lambda knots, values, target: knots[0])
    bad = fuel_plane.height_of_volume(tank, up, 0.3 * capacity)
    assert bad == pytest.approx(good, abs=1e-9)
    assert fuel_plane.wet_volume(tank, up, bad) == pytest.approx(0.3 * capacity, rel=1e-10)


def test_the_height_search_needs_no_fallback(monkeypatch):
    # cost contract: bisection over the vertex heights, two interior points of the
    # bracket, one check; a Newton solve that failed would fall back to ~40 bisections
    calls = []
    real = fuel_plane.wet_volume
    monkeypatch.setattr(fuel_plane, "wet_volume", lambda *a: calls.append(1) or real(*a))
    rng = np.random.default_rng(8)
    for _ in range(6):
        tank = random_tank(rng)
        up = fuel_plane.up_direction(rng.normal(size=3))
        capacity = tetrahedra.polyhedron(tank.vertices, tank.faces).mass
        levels = len(np.unique(tank.vertices @ up))
        calls.clear()
        h = fuel_plane.height_of_volume(tank, up, rng.uniform(0.05, 0.95) * capacity, capacity)
        assert len(calls) <= math.ceil(math.log2(levels)) + 3
        assert math.isfinite(h)
