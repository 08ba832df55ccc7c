"""The nonlinear and linear solvers. Knows nothing of physics: it sees a residual, a Jacobian
and the named blocks of a mixed space. Four rooms and the tolerances:

- `newton`: Newton on PETSc SNES (`NewtonSolver`, `NewtonOptions`, `NewtonResult`): the SNES
  set-up, its callbacks, the step limit, the per-field convergence test, the retry;
- `fieldsplit`: the fields' owned dofs and PCFIELDSPLIT's blocks (`Splits`), the options of
  each block's solver (`fieldsplit_options`, `LU_OPTIONS`, `AMG_COARSENING`), a field's form
  handed over as its block (`FieldForm`);
- `schur`: the Schur complements the caller approximates (`SumOfInverses`, `Complements`);
- `linear`: one linear solve by LU (`solve_linear`);
- `tolerances`: the paper's Newton tolerances, pure Python (the scene's defaults read them).

The public names load from here on first use (``from fibrotaxis.solve import NewtonSolver``),
so that `tolerances` needs no PETSc. It imports only `compat`; every other stage may import it.
"""

from importlib import import_module

#: public name -> its module
_API = {**dict.fromkeys(("NewtonOptions", "NewtonResult", "NewtonSolver", "MAX_HALVINGS"),
                        "newton"),
        **dict.fromkeys(("LU_OPTIONS", "NODAL_AMG", "AMG_COARSENING", "fieldsplit_options",
                         "FieldForm", "split_name", "split_index_sets", "split_block", "Splits",
                         "owned", "field_dofs", "is_mixed"), "fieldsplit"),
        **dict.fromkeys(("SumOfInverses", "Complements"), "schur"),
        "solve_linear": "linear"}

__all__ = list(_API)


def __getattr__(name):
    if name in _API:
        return getattr(import_module(f"fibrotaxis.solve.{_API[name]}"), name)
    raise AttributeError(f"module 'fibrotaxis.solve' has no attribute {name!r}")
