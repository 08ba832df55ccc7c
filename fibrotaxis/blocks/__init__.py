"""The physics blocks a scene composes (its `scene.physics` list), one file each.

A block declares its name, the blocks it needs, the scene sections it reads (with their keys),
the fields it adds to the mixed space and its term of the residual, written with the UFL forms
of `fibrotaxis.forms` (see `block.py` for what a term is given). A scene's residual is the sum
of its blocks' terms, and its mixed space the union of their fields, both in the order of
`BLOCKS`. A new block is one new file here and one line in `_REGISTERED` (docs/extending.md).

Pure Python and UFL: importable without dolfinx (the scene validation reads the declarations).
"""

from __future__ import annotations

from fibrotaxis.blocks import cahn_hilliard, fibers, mesh_motion, navier_stokes, solid, surface_stress, wetting
from fibrotaxis.blocks.block import Block, Complement, Field

__all__ = ["Block", "Complement", "Field", "BLOCKS", "register"]

_REGISTERED = [
    navier_stokes.BLOCK,
    cahn_hilliard.BLOCK,
    wetting.BLOCK,
    solid.BLOCK,
    fibers.BLOCK,
    mesh_motion.BLOCK,
    surface_stress.BLOCK,
]

#: every block by name, in the order of the residual's terms and of the mixed space's fields
BLOCKS: dict[str, Block] = {}


def register(block: Block) -> Block:
    """Make `block` available to scenes (its name must be new); returns it."""
    if block.name in BLOCKS:
        raise ValueError(f"a physics block named {block.name!r} is already registered")
    for section, keys in block.keys.items():
        if section not in block.sections:
            raise ValueError(f"block {block.name!r} declares keys of '[{section}]', "
                             "which is not among its sections")
    BLOCKS[block.name] = block
    return block


for _block in _REGISTERED:
    register(_block)
