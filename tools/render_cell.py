"""Render the valve-body cell to a PNG: ``.venv/bin/python tools/render_cell.py [out.png]``."""

import sys

from masl_ros.genes import valve_body_reference_genes
from masl_ros.sim.cell import Cell
from masl_ros.sim.render import cell_image, save_png


def main(path='docs/cell.png'):
    """Run one reference attempt (the plug ends in the hole) and save the picture."""
    cell = Cell(task='valve_body')
    cell.run_attempt(valve_body_reference_genes(), 0)
    save_png(cell_image(cell), path)
    cell.close()
    print(f'wrote {path}')


if __name__ == '__main__':
    main(*sys.argv[1:])
