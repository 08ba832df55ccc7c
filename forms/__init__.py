"""UFL weak forms, one module per physics block (fluid, wetting, solid, fibers, mesh motion).

Installed as ``fibrotaxis.forms``.
"""
