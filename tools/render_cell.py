"""Render the valve-body cell to a PNG: ``.venv/bin/python tools/render_cell.py [out.png]``."""

import sys

from masl_ros.genes import valve_body_reference_genes
from masl_ros.sim.cell import Cell
from masl_ros.sim.render import save_cell_picture


def main(path='docs/cell.png'):
    """Run one reference attempt (the plug ends in the middle hole) and save the picture."""
    cell = Cell(task='valve_body')
    result = cell.run_attempt(valve_body_reference_genes(), 0)
    save_cell_picture(cell, path, detail_title='valve body: plug in the middle hole (arm hidden)')
    cell.close()
    print(f'wrote {path} after a {result.outcome.name} attempt: {result.detail}')


if __name__ == '__main__':
    main(*sys.argv[1:])
