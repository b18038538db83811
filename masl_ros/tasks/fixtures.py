"""Static fixture geometry from convex pieces: a plate with round, chamfered holes."""

import numpy as np
import pybullet
from scipy.spatial import ConvexHull


def _square_hole_sector(hole_radius_m, cell_half_m, chamfer_m, height_m, angle_0, angle_1):
    """
    Return the convex vertices of one sector of a square cell around a round hole.

    The sector is the cell square cut by the two rays at ``angle_0`` and ``angle_1``
    and by the chord of the hole polygon, whose flat face is at ``hole_radius_m``; the top
    inner edge is bevelled by ``chamfer_m`` at 45 degrees.
    """
    half_angle = (angle_1 - angle_0) / 2.0
    corner_radius = hole_radius_m / np.cos(half_angle)
    outline = []
    for angle in (angle_0, angle_1):
        direction = np.array([np.cos(angle), np.sin(angle)])
        outline.append(direction * cell_half_m / np.max(np.abs(direction)))
    corners = [np.array([x, y]) * cell_half_m for x in (-1, 1) for y in (-1, 1)]
    for corner in corners:
        angle = np.arctan2(corner[1], corner[0])
        if (angle - angle_0) % (2 * np.pi) < angle_1 - angle_0:
            outline.append(corner)
    vertices = [(x, y, z) for x, y in outline for z in (0.0, height_m)]
    for angle in (angle_0, angle_1):
        direction = np.array([np.cos(angle), np.sin(angle)])
        inner = direction * corner_radius
        bevel = direction * (hole_radius_m + chamfer_m) / np.cos(half_angle)
        vertices += [(*inner, 0.0), (*inner, height_m - chamfer_m), (*bevel, height_m)]
    return vertices


def holed_plate(client, position, hole_centres_xy, hole_radius_m, cell_half_m, height_m,
                chamfer_m, margin_m, sectors=16, rgba=(0.55, 0.6, 0.65, 1.0),
                floor_rgba=(0.12, 0.12, 0.14, 1.0)):
    """
    Create a static plate: square cells of side ``2 cell_half_m``, one round hole each.

    Holes are ``sectors``-gons whose flat faces lie at ``hole_radius_m`` (a cylinder of that
    radius just fits), bevelled by ``chamfer_m``; under the holes a floor slab stops the part.
    The plate's top is at ``position[2] + height_m``. Every convex piece is its own static
    body, since pybullet sets the collision margin (which inflates hulls) per body only.
    The floor slab is dark (``floor_rgba``) so the holes show in a picture. A visual-only
    stand fills the space down to the floor. Returns the body ids.
    """
    edges = np.linspace(0.0, 2 * np.pi, sectors + 1) + np.pi / sectors
    bodies = []
    for centre in hole_centres_xy:
        for angle_0, angle_1 in zip(edges[:-1], edges[1:]):
            vertices = [(x + centre[0], y + centre[1], z) for x, y, z in _square_hole_sector(
                hole_radius_m, cell_half_m, chamfer_m, height_m, angle_0, angle_1)]
            bodies.append(static_body(
                client, position,
                pybullet.createCollisionShape(pybullet.GEOM_MESH, vertices=vertices,
                                              physicsClientId=client),
                pybullet.createVisualShape(pybullet.GEOM_MESH, vertices=vertices,
                                           indices=_hull_indices(vertices), rgbaColor=rgba,
                                           physicsClientId=client)))
    centres = np.asarray(hole_centres_xy)
    half_extents = [np.ptp(centres[:, 0]) / 2 + cell_half_m,
                    np.ptp(centres[:, 1]) / 2 + cell_half_m, 0.005]
    floor_centre = [centres[:, 0].mean(), centres[:, 1].mean(), -0.005]
    bodies.append(static_body(
        client, position,
        pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half_extents,
                                      collisionFramePosition=floor_centre,
                                      physicsClientId=client),
        pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=half_extents,
                                   visualFramePosition=floor_centre, rgbaColor=floor_rgba,
                                   physicsClientId=client)))
    for body in bodies:
        pybullet.changeDynamics(body, -1, collisionMargin=margin_m, physicsClientId=client)
    stand_half = [half_extents[0] + 0.03, half_extents[1] + 0.03, position[2] / 2 - 0.005]
    stand = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=stand_half,
                                       rgbaColor=(0.35, 0.3, 0.25, 1.0), physicsClientId=client)
    stand_centre = [position[0] + floor_centre[0], position[1] + floor_centre[1],
                    stand_half[2]]
    bodies.append(static_body(client, stand_centre, -1, stand))
    return bodies


def static_body(client, position, shape, visual, orientation=(0.0, 0.0, 0.0, 1.0)):
    """
    Return a new static body of collision ``shape`` and ``visual`` (ids, -1 for none).

    Maximal coordinates: a static rigid body, which Bullet leaves asleep, instead of a
    fixed-base multibody with no joints, which it updates every step.
    """
    return pybullet.createMultiBody(0.0, shape, visual, basePosition=position,
                                    baseOrientation=orientation, useMaximalCoordinates=True,
                                    physicsClientId=client)


def _hull_indices(vertices):
    """Return outward-wound triangle indices of the hull of ``vertices`` (visual mesh)."""
    points = np.asarray(vertices)
    hull = ConvexHull(points)
    triangles = []
    for (a, b, c), equation in zip(hull.simplices, hull.equations):
        normal = np.cross(points[b] - points[a], points[c] - points[a])
        triangles += [a, b, c] if np.dot(normal, equation[:3]) > 0 else [a, c, b]
    return [int(index) for index in triangles]
