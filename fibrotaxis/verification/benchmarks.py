"""Published reference values the built-in benchmark scenes are checked against (used by
scripts/turek_hron.py and the tests). Pure data.

Turek & Hron (2006), "Proposal for numerical benchmarking of fluid-structure interaction
between an elastic object and laminar incompressible flow" (and the FeatFlow tables): point A's
displacement [m] and the drag and lift on cylinder + flag [N per metre of depth], steady cases,
and the periodic ones as mean, amplitude and frequency [Hz] (the publication's finest level
and smallest step; CSM3 at Δt = 0.005 s, the last periods before t = 10 s).
"""

#: scene name -> quantity (a summary.json key) -> reference value
TUREK_HRON = {
    "turek_hron_cfd1": {"drag_N_per_m": 14.29, "lift_N_per_m": 1.119},
    "turek_hron_csm1": {"ux_A_m": -7.187e-3, "uy_A_m": -66.10e-3},
    "turek_hron_fsi1": {"ux_A_m": 2.27e-5, "uy_A_m": 8.209e-4, "drag_N_per_m": 14.295,
                        "lift_N_per_m": 0.7638},
}

#: scene name -> quantity -> (mean, amplitude, frequency [Hz]) of the periodic state
TUREK_HRON_PERIODIC = {
    # CFD3's drag at the shedding frequency, as printed: with the cylinder off the channel's
    # centre line the drag oscillates at it, not only at twice it (ours does: 4.33 Hz, coarse)
    "turek_hron_cfd3": {"drag_N_per_m": (439.45, 5.6183, 4.3956),
                        "lift_N_per_m": (-11.893, 437.81, 4.3956)},
    "turek_hron_csm3": {"ux_A_m": (-14.305e-3, 14.305e-3, 1.0995),
                        "uy_A_m": (-63.607e-3, 65.160e-3, 1.0995)},
    "turek_hron_fsi2": {"ux_A_m": (-14.58e-3, 12.44e-3, 3.8), "uy_A_m": (1.23e-3, 80.6e-3, 2.0),
                        "drag_N_per_m": (208.83, 73.75, 3.8), "lift_N_per_m": (0.88, 234.2, 2.0)},
    "turek_hron_fsi3": {"ux_A_m": (-2.69e-3, 2.53e-3, 10.9), "uy_A_m": (1.48e-3, 34.38e-3, 5.3),
                        "drag_N_per_m": (457.3, 22.66, 10.9), "lift_N_per_m": (2.22, 149.78, 5.3)},
}

#: the same group's later values on finer meshes and steps, where this project holds them:
#: Turek, Hron, Mádlík, Razzaq, Wobker & Acker (2010), "Numerical simulation and benchmarking
#: of a monolithic multigrid solver for fluid-structure interaction problems with application
#: to hemodynamics", in Fluid Structure Interaction II, pp. 193-220 (FSI3 as quoted by the
#: Feel++ book's Turek-Hron FSI page). FSI3's drag amplitude there is 22 % above 2006's.
TUREK_HRON_PERIODIC_2010 = {
    "turek_hron_fsi3": {"ux_A_m": (-2.88e-3, 2.72e-3, 10.9), "uy_A_m": (1.47e-3, 34.99e-3, 5.5),
                        "drag_N_per_m": (460.5, 27.74, 10.9), "lift_N_per_m": (2.50, 153.91, 5.5)},
}
