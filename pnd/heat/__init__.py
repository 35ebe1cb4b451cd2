"""Heat transfer: SPH heat conduction between particles.

Import it explicitly (``from pnd.heat import HeatConduction``); ``import pnd``
does not, so scenes without heat carry no temperature fields and pay nothing.
"""
from pnd.heat.conduction import HEAT_FIELDS, HeatConduction, heat_content, heat_flow, set_material
from pnd.heat.heater import Heater, Thermometer
from pnd.heat.kernel import lucy_dw_over_r, lucy_sigma, lucy_w

__all__ = ["HeatConduction", "Heater", "Thermometer", "set_material", "heat_content", "heat_flow", "HEAT_FIELDS",
           "lucy_sigma", "lucy_w", "lucy_dw_over_r"]
