"""Headless picture of a cell: pybullet's software renderer, saved as PNG by matplotlib."""

import numpy as np
import pybullet


def cell_image(cell, width=960, height=720, target=None, distance_m=1.0, yaw_deg=55.0,
               pitch_deg=-22.0):
    """Return an RGB uint8 image (height, width, 3) of the cell from an orbit camera."""
    if target is None:
        target = cell.task.home_pose()[:3, 3] + np.array([-0.2, 0.0, 0.12])
    view = pybullet.computeViewMatrixFromYawPitchRoll(
        list(target), distance_m, yaw_deg, pitch_deg, 0.0, 2, physicsClientId=cell.client)
    projection = pybullet.computeProjectionMatrixFOV(45.0, width / height, 0.02, 5.0,
                                                     physicsClientId=cell.client)
    _, _, rgba, _, _ = pybullet.getCameraImage(
        width, height, view, projection, renderer=pybullet.ER_TINY_RENDERER,
        physicsClientId=cell.client)
    return np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4))[:, :, :3]


def save_png(image, path):
    """Write an RGB image to ``path`` as PNG (matplotlib, no display needed)."""
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot
    pyplot.imsave(path, image)
