"""Headless picture of a cell: pybullet's software renderer, saved as PNG by matplotlib."""

import contextlib

import numpy as np
import pybullet


def cell_image(cell, width=960, height=720, target=None, distance_m=1.0, yaw_deg=50.0,
               pitch_deg=-25.0, light_direction=(0.3, -1.0, 2.0)):
    """
    Return an RGB uint8 image (height, width, 3) of the cell from an orbit camera.

    The default camera is aimed between the arm and the fixture, close enough for the
    part and the fixture to be seen next to the whole arm.
    """
    if target is None:
        target = cell.task.home_pose()[:3, 3] + np.array([-0.2, 0.0, 0.17])
    view = pybullet.computeViewMatrixFromYawPitchRoll(
        list(target), distance_m, yaw_deg, pitch_deg, 0.0, 2, physicsClientId=cell.client)
    projection = pybullet.computeProjectionMatrixFOV(45.0, width / height, 0.02, 5.0,
                                                     physicsClientId=cell.client)
    _, _, rgba, _, _ = pybullet.getCameraImage(
        width, height, view, projection, renderer=pybullet.ER_TINY_RENDERER,
        lightDirection=list(light_direction), physicsClientId=cell.client)
    return np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4))[:, :, :3]


@contextlib.contextmanager
def arm_hidden(cell):
    """Make every robot link but the part invisible for the block (colours restored after)."""
    robot, client = cell.robot, cell.client
    part_links = {robot.link(name) for name in cell.task.contact_links()}
    colours = {shape[1]: shape[7] for shape in pybullet.getVisualShapeData(
        robot.body, physicsClientId=client) if shape[1] not in part_links}
    try:
        for link in colours:
            pybullet.changeVisualShape(robot.body, link, rgbaColor=[1.0, 1.0, 1.0, 0.0],
                                       physicsClientId=client)
        yield
    finally:
        for link, rgba in colours.items():
            pybullet.changeVisualShape(robot.body, link, rgbaColor=list(rgba),
                                       physicsClientId=client)


def fixture_image(cell, width=480, height=720, distance_m=0.26, yaw_deg=95.0,
                  pitch_deg=-72.0):
    """Return a close view from above of the fixture and the part, with the arm hidden."""
    target = cell.task.home_pose()[:3, 3]
    with arm_hidden(cell):
        return cell_image(cell, width, height, target, distance_m, yaw_deg, pitch_deg)


def save_cell_picture(cell, path, detail_title='fixture close-up (arm hidden)'):
    """Write the cell view and, beside it, a close-up of the fixture and part as PNG."""
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib.figure import Figure
    panels = [(cell_image(cell), 'IRB-140 cell'), (fixture_image(cell), detail_title)]
    height = panels[0][0].shape[0]
    width = sum(image.shape[1] for image, _ in panels)
    figure = Figure(figsize=(width / 100.0, height / 100.0), dpi=100)
    left = 0
    for image, title in panels:
        axes = figure.add_axes([left / width, 0.0, image.shape[1] / width, 1.0])
        axes.imshow(image)
        axes.set_axis_off()
        axes.text(0.03, 0.96, title, transform=axes.transAxes, fontsize=13)
        left += image.shape[1]
    figure.savefig(path)
