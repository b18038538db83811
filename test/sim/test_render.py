"""Specification of the headless cell picture (pybullet's software renderer)."""

import numpy as np
import pybullet

from masl_ros.sim.render import arm_hidden, fixture_image, save_cell_picture


def _colours(cell):
    return [shape[7] for shape in pybullet.getVisualShapeData(cell.robot.body,
                                                              physicsClientId=cell.client)]


def test_hiding_the_arm_restores_its_colours_afterwards(cell):
    before = _colours(cell)
    with arm_hidden(cell):
        assert _colours(cell) != before
    assert _colours(cell) == before


def test_the_fixture_close_up_shows_the_dark_hole_floors(cell):
    image = fixture_image(cell, width=160, height=240)
    dark = np.all(image < 60, axis=2)
    assert dark.mean() > 0.002   # two open holes (the plug fills the middle one)


def test_the_picture_is_a_png_of_both_panels(cell, tmp_path):
    path = tmp_path / 'cell.png'
    save_cell_picture(cell, path)
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
