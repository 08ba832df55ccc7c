"""Verification problems with exact answers, shared by the tests (which assert) and
``scripts/verify_time_and_solid.py`` (which prints the tables): time integration on ODEs
(`ode`), the solid (`solid_cases`) and its hard cases (`stiff`), the fluid on rigid walls
(`fluid`), the small-strain wetting ridge (`ridge`) and the published benchmark values
(`benchmarks`). It may import every stage but `studies` and the command line."""

from fibrotaxis.verification.ode import (TIGHT, Oscillator, _ode, amplification_factor, observed_orders,
                  oscillator_energies, oscillator_error)
from fibrotaxis.verification.solid_cases import (StaticSolid, _material, closed_form_P, linearised_moduli,
                          manufactured_error, oscillating_layer_energy, paper_P_star, ufl_P_at,
                          uniaxial_fe, uniaxial_fe_lateral_free, uniaxial_semi_analytic)
from fibrotaxis.verification.stiff import homogeneous_deformation, locking_table, ridge_load, stiff_cases

__all__ = ["TIGHT", "Oscillator", "amplification_factor", "observed_orders",
           "oscillator_energies", "oscillator_error", "StaticSolid", "closed_form_P",
           "homogeneous_deformation", "linearised_moduli", "locking_table", "manufactured_error",
           "oscillating_layer_energy", "paper_P_star", "ridge_load", "stiff_cases", "ufl_P_at",
           "uniaxial_fe", "uniaxial_fe_lateral_free", "uniaxial_semi_analytic",
           "_ode", "_material"]   # the last two: building blocks some tests reuse
