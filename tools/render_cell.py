"""
Render a task's cell to a PNG: ``.venv/bin/python tools/render_cell.py [out.png] [task]``.

    tools/render_cell.py docs/cell.png valve_body
    tools/render_cell.py docs/sun_gear.png sun_gear
"""

import sys

import pybullet

from masl_ros.sim.cell import Cell
from masl_ros.sim.render import save_cell_picture
from masl_ros.tasks.presets import sun_gear_reference_genes, valve_body_reference_genes

# task -> (reference genes, title of the close-up)
PICTURES = {
    'valve_body': (valve_body_reference_genes,
                   'valve body: plug in the middle hole (arm hidden)'),
    'sun_gear': (sun_gear_reference_genes,
                 'sun gear in mesh (arm, hub plate hidden)'),
}


def main(path='docs/cell.png', task='valve_body'):
    """Run one reference attempt (seed 0: the part ends assembled) and save the picture."""
    genes, title = PICTURES[task]
    cell = Cell(task=task)
    result = cell.run_attempt(genes(), 0)
    for body in getattr(cell.task, 'hub_plate', []):   # the plate hides the planets' mesh
        pybullet.removeBody(body, physicsClientId=cell.client)
    save_cell_picture(cell, path, detail_title=title)
    cell.close()
    print(f'wrote {path} after a {result.outcome.name} attempt: {result.detail}')


if __name__ == '__main__':
    main(*sys.argv[1:])
