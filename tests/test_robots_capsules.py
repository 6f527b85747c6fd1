"""Capsules fitted from any collision geometry (robots/capsule_fit.py): every element inside its segment's
capsule on every bundled robot, the fit tight, within a small factor of a closed mesh's volume, and
one capsule around all the elements of a merged link."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from arms import ARMS, write_arm

import robots
from robots import capsule_fit
from robots.collision_geometry import support_points_element, to_link


def _element_points_link(element, n=360) -> np.ndarray:
    """Points of the element's surface whose hull is the element: vertices, corners, rims, sphere."""
    if element.kind in ("box", "mesh"):
        return to_link(element, support_points_element(element))
    phi = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = element.radius_m
    if element.kind == "cylinder":
        pts = [np.column_stack([r * np.cos(phi), r * np.sin(phi), np.full(n, z)])
               for z in (-element.length_m / 2, element.length_m / 2)]
        return to_link(element, np.vstack(pts))
    u = np.random.default_rng(1).normal(size=(4000, 3))
    return to_link(element, r * u / np.linalg.norm(u, axis=1, keepdims=True))


@pytest.mark.parametrize("name", ("cora", *ARMS))
def test_every_collision_vertex_lies_inside_its_capsule(name):
    robot = robots.load(name)
    assert len(robot.collision_elements) == len(robot.element_segment) > 0
    assert sorted(set(robot.element_segment)) == list(range(len(robot.segments)))  # each segment encloses some
    for k, element in zip(robot.element_segment, robot.collision_elements):
        seg, slack = robot.segments[k], robot.segment_slack_m[k]
        assert seg.link == element.link and slack == 0.0
        cap = capsule_fit.CapsuleFit(seg.a_link_m, seg.b_link_m, seg.radius_m)
        pts = _element_points_link(element)
        assert capsule_fit.outside_m(pts, cap).max() <= 1e-9, seg.name


def test_fitted_capsule_is_tight_along_its_axis(rng):
    """Each fit touches its points: on the side (the radius) and at both end caps (the length)."""
    for _ in range(20):
        pts = rng.normal(size=(300, 3)) * rng.uniform(0.01, 0.3, 3) + rng.normal(size=3)
        cap = capsule_fit.fit_points(pts)
        out = capsule_fit.outside_m(pts, cap)
        assert out.max() <= 1e-9
        a, b = cap.a_link_m, cap.b_link_m
        if np.linalg.norm(b - a) > 0:
            u = (b - a) / np.linalg.norm(b - a)
            t = (pts - a) @ u
            assert np.min(np.abs(out[t >= np.linalg.norm(b - a) - 1e-12])) < 1e-9  # touches the b cap
            assert np.min(np.abs(out[t <= 1e-12])) < 1e-9  # and the a cap


def test_fit_of_a_sampled_cylinder_recovers_it():
    mesh = trimesh.creation.cylinder(radius=0.05, height=0.4, sections=256)
    cap = capsule_fit.fit_points(np.asarray(mesh.vertices))
    assert cap.radius_m == pytest.approx(0.05, abs=1e-6)
    assert abs(cap.b_link_m[2] - cap.a_link_m[2]) == pytest.approx(0.4, abs=1e-6)  # the caps hold the rims


def test_capsule_volume_is_within_a_factor_of_the_mesh(arm):
    from robots.collision_geometry import element_volume_m3, mesh_is_closed

    closed = [(arm.segments[k], e) for k, e in zip(arm.element_segment, arm.collision_elements)
              if e.kind == "mesh" and mesh_is_closed(e)]
    assert len(closed) >= 5
    for seg, element in closed:
        cap = capsule_fit.CapsuleFit(seg.a_link_m, seg.b_link_m, seg.radius_m)
        assert 1.0 <= cap.volume_m3 / element_volume_m3(element) < 4.0, seg.name


def test_merged_links_give_one_capsule_per_link(panda, tmp_path):
    """The Panda's fingers: four boxes each, one capsule around them (enclosure: the test above)."""
    names = [s.name for s in panda.segments]
    assert names[-2:] == ["panda_leftfinger", "panda_rightfinger"] and len(names) == 10
    finger = names.index("panda_leftfinger")
    assert [panda.collision_elements[i].kind for i, k in enumerate(panda.element_segment) if k == finger] == ["box"] * 4
    write_arm(tmp_path)
    (tmp_path / "robot.yaml").write_text("urdf: myarm.urdf\nmerged_links: [l2]\n")
    robot = robots.load(tmp_path / "robot.yaml")
    assert [s.name for s in robot.segments] == ["l1", "l2", "l3"] and robot.element_segment == (0, 1, 1, 2)
    # the capsule holds the mesh (a 0.3 m box along x) and the sphere (r 0.04 at x 0.3)
    cap = robot.segments[1]
    mesh, sphere = robot.collision_elements[1], robot.collision_elements[2]
    pts = np.vstack([to_link(mesh, support_points_element(mesh)), _element_points_link(sphere)])
    assert capsule_fit.outside_m(pts, capsule_fit.CapsuleFit(cap.a_link_m, cap.b_link_m, cap.radius_m)).max() <= 1e-9
    (tmp_path / "robot.yaml").write_text("urdf: myarm.urdf\nmerged_links: [tip]\n")
    with pytest.raises(robots.RobotError, match="merged_links: link 'tip' carries no segments"):
        robots.load(tmp_path / "robot.yaml")
    (tmp_path / "robot.yaml").write_text("urdf: myarm.urdf\nmerged_links: l2\n")
    with pytest.raises(robots.RobotError, match="merged_links must be a list"):
        robots.load(tmp_path / "robot.yaml")
