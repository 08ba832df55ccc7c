"""The physics blocks a scene composes (its `scene.physics` list), one file each.

A block declares, in its file: its name, the blocks it needs, the scene sections it reads with
their keys (`keys.py`: type, default, range, meaning), its cross-key rules on those sections,
its scaled inputs (the typed dimensionless numbers its term uses, made from the scene and the
shared scales), the fields it adds to the mixed space and its term of the residual, written with
the UFL forms of `fibrotaxis.forms` (see `block.py` for what a term is given). The scene
(`fibrotaxis.scene`) checks the keys and rules, the parameters (`fibrotaxis.parameters`) make
the inputs, the problem (`fibrotaxis.problem`) composes the terms: they sit above the blocks and
pass a block the scene table it reads; a block imports none of them. A scene's residual is the
sum of its blocks' terms, and its mixed space the union of their fields, both in the order of
`BLOCKS`. A new block is one new file here and one line in `_REGISTERED` (docs/extending.md).

Pure Python and UFL: importable without dolfinx (the scene validation reads the declarations).
"""

from __future__ import annotations

from fibrotaxis.blocks import cahn_hilliard, fibers, mesh_motion, navier_stokes, solid, surface_stress, wetting
from fibrotaxis.blocks.block import Block, Complement, Field, Scaled, Scales

__all__ = ["Block", "Complement", "Field", "Scaled", "Scales", "BLOCKS", "register"]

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
    """Make `block` available to scenes (its name, and that of its scaled inputs, must be new);
    returns it."""
    if block.name in BLOCKS:
        raise ValueError(f"a physics block named {block.name!r} is already registered")
    for section, keys in block.keys.items():
        if section not in block.sections:
            raise ValueError(f"block {block.name!r} declares keys of '[{section}]', "
                             "which is not among its sections")
    inputs = {b.scaled.name for b in BLOCKS.values() if b.scaled is not None}
    if block.scaled is not None and block.scaled.name in inputs:
        raise ValueError(f"block {block.name!r} names its scaled inputs "
                         f"{block.scaled.name!r}, as another block does")
    BLOCKS[block.name] = block
    return block


for _block in _REGISTERED:
    register(_block)
