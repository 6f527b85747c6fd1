"""Showcase ``reactive`` (scenes/showcases/reactive.py): its claims hold with the obstacle's speed
changed by ±10 % (the ±3/±6 mm moves are tests/test_showcases.py's, as for every showcase)."""

import pytest

from scenes import showcases
from scenes.showcases import reactive


@pytest.mark.parametrize("factor", reactive.SPEED_FACTORS)
def test_claims_hold_with_the_obstacle_slower_and_faster(factor):
    scene = reactive.with_speed(showcases.base_scene("reactive"), factor)
    result = showcases.run("reactive", scene)
    assert result.ok, [(c.name, c.measured) for c in result.claims if not c.holds]


def test_with_speed_keeps_the_path_and_scales_the_times():
    scene = showcases.base_scene("reactive")
    fast = reactive.with_speed(scene, 1.1)
    m, f = scene.obstacle_motions[0], fast.obstacle_motions[0]
    assert (f.points_m == m.points_m).all() and f.times_s[-1] == pytest.approx(m.times_s[-1] / 1.1)
    assert reactive.vary(scene, "static").obstacle_motions == ()
    assert reactive.vary(scene, "blind").switches.obstacles is False
