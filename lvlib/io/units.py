"""Column headers, their quantities and exact factors to SI; the columns each
file requires.  (The sign rules of the quantities are
:data:`lvlib.model.messages.SIGN_RULES`, which the models check too.)

The unit of a column is part of its header (``x_m``, ``mass_kg`` ...).  The US
customary headers of the 1960s NASA tables (``x_in``, ``weight_lb``,
``ei_lbin2``, ``kappa_rad_per_inlb``, ``cna_s_ft2`` ...) are accepted too and
converted exactly to SI on load.  Their mass unit is the lbf s^2/in (the
"slinch", ``LBF / IN`` kg), so a mass moment of inertia is in lbf s^2 in
(``pitch_inertia_lbs2in``, ``LBF * IN`` kg m^2) and a pitch inertia per unit
length in lbf s^2 in^2 / in = lbf s^2 (``rotary_inertia_lbs2``, ``LBF`` kg m).
"""

from __future__ import annotations

# Exact conversion factors (international inch, foot and avoirdupois pound;
# the pound-force is the weight of one pound mass under standard gravity
# 9.80665 m/s^2, so a weight in lb is a mass of the same number of lb).
IN = 0.0254  # m
FT = 0.3048  # m
LB_MASS = 0.45359237  # kg
LBF = LB_MASS * 9.80665  # N

# header -> (quantity, factor to SI); factor None: a text column kept as is
UNITS: dict[str, dict[str, tuple[str, float]]] = {
    "stations.csv": {
        "label": ("label", None),
        "x_m": ("x", 1.0),
        "x_in": ("x", IN),
        "x_ft": ("x", FT),
        "mass_kg": ("mass", 1.0),
        "weight_lb": ("mass", LB_MASS),
        "weight_N": ("mass", 1.0 / 9.80665),
        "cna_s_m2": ("cna_s", 1.0),
        "cna_s_ft2": ("cna_s", FT**2),
        "cna_s_in2": ("cna_s", IN**2),
        # optional extended-model columns (issue 9): axial drag C_D S, the
        # integral of the body couple s = D D' dC_N_alpha S/dx / 4 over the
        # station's share, and the body diameter
        "cd_s_m2": ("cd_s", 1.0),
        "cd_s_ft2": ("cd_s", FT**2),
        "cd_s_in2": ("cd_s", IN**2),
        "cma_s_m3": ("cma_s", 1.0),
        "cma_s_in3": ("cma_s", IN**3),
        "cma_s_ft3": ("cma_s", FT**3),
        "diameter_m": ("diameter", 1.0),
        "diameter_in": ("diameter", IN),
        "diameter_ft": ("diameter", FT),
        # optional Timoshenko column (issue 18): the station's own pitch
        # inertia about its centre.  The decks' mass unit is lbf s^2/in (the
        # "slinch", LBF/IN kg), so their inertia unit is lbf s^2 in (slinch
        # in^2) = LBF*IN kg m^2 = 0.1129848290276167 kg m^2 exactly; lbf s^2 ft
        # is the slug ft^2, LBF*FT = 1.3558179483314004 kg m^2
        "pitch_inertia_kgm2": ("pitch_inertia", 1.0),
        "pitch_inertia_lbs2in": ("pitch_inertia", LBF * IN),
        "pitch_inertia_lbs2ft": ("pitch_inertia", LBF * FT),
    },
    "stiffness.csv": {
        "x_m": ("x", 1.0),
        "x_in": ("x", IN),
        "x_ft": ("x", FT),
        "ei_Nm2": ("ei", 1.0),
        "ei_lbin2": ("ei", LBF * IN**2),
        "ei_lbft2": ("ei", LBF * FT**2),
        # optional shear stiffness kappa G A (issue 18), on EI's rows and
        # with EI's interpolation
        "kga_N": ("kga", 1.0),
        "kga_lbf": ("kga", LBF),
    },
    "joints.csv": {
        "label": ("label", None),
        "x_m": ("x", 1.0),
        "x_in": ("x", IN),
        "x_ft": ("x", FT),
        # a joint spread over a segment (distributed vehicles: LAR-12004's
        # reading of its decks, lvlib.model.spread_joint)
        "x_aft_m": ("x_aft", 1.0),
        "x_aft_in": ("x_aft", IN),
        "x_aft_ft": ("x_aft", FT),
        "x_fwd_m": ("x_fwd", 1.0),
        "x_fwd_in": ("x_fwd", IN),
        "x_fwd_ft": ("x_fwd", FT),
        "kappa_rad_per_Nm": ("kappa", 1.0),
        "kappa_rad_per_inlb": ("kappa", 1.0 / (LBF * IN)),
        "kappa_rad_per_ftlb": ("kappa", 1.0 / (LBF * FT)),
    },
    # distributed-property vehicles ([model] kind = "distributed", see
    # lvlib.model.distributed): properties per unit length, linear between rows
    "properties.csv": {
        "x_m": ("x", 1.0),
        "x_in": ("x", IN),
        "x_ft": ("x", FT),
        "mass_per_length_kg_per_m": ("mass_per_length", 1.0),
        # lbf s^2/in^2 (the NASA decks' unit): (lbf s^2/in) is a mass of
        # LBF/IN kg, per inch of length
        "mass_per_length_lbs2_per_in2": ("mass_per_length", LBF / IN**2),
        "ei_Nm2": ("ei", 1.0),
        "ei_lbin2": ("ei", LBF * IN**2),
        "ei_lbft2": ("ei", LBF * FT**2),
        "dcna_s_dx_m2_per_m": ("dcna_s_dx", 1.0),
        "dcna_s_dx_in2_per_in": ("dcna_s_dx", IN),
        "dcd_s_dx_m2_per_m": ("dcd_s_dx", 1.0),
        "dcd_s_dx_in2_per_in": ("dcd_s_dx", IN),
        "diameter_m": ("diameter", 1.0),
        "diameter_in": ("diameter", IN),
        "diameter_ft": ("diameter", FT),
        "k1": ("k1", 1.0),
        "k2": ("k2", 1.0),
        # optional Timoshenko columns (issue 18), linear between rows: the
        # shear stiffness kappa G A, and rho I, the pitch inertia of a unit
        # length about its own centre [kg m^2/m = kg m]; in the decks' units
        # lbf s^2 in^2 per in = lbf s^2, a mass times a length: LBF kg m
        "kga_N": ("kga", 1.0),
        "kga_lbf": ("kga", LBF),
        "rotary_inertia_kg_m": ("rotary_inertia", 1.0),
        "rotary_inertia_lbs2": ("rotary_inertia", LBF),
    },
}
REQUIRED = {
    "stations.csv": ("x", "mass"),
    "stiffness.csv": ("x", "ei"),
    "joints.csv": ("kappa",),  # and x, or x_aft and x_fwd (lvlib.io.load)
    "properties.csv": ("x", "mass_per_length", "ei"),
}
