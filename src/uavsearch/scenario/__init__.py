"""Scenario: target grid and prior map, drift, sensor and platform (Sect. 2)."""

from .bayes import bayes_update, glimpse_map, observe_nothing
from .drift import Drift
from .generators import GENERATORS, check_design, dense_instance, generate, scattered_instance
from .io import load_scenario, save_scenario, scenario_from_dict, scenario_to_dict
from .platform import PLATFORM_KINDS, Platform
from .scenario import Scenario, validate_prior
from .sensor import Sensor

__all__ = [
    "GENERATORS", "PLATFORM_KINDS", "Drift", "Platform", "Scenario", "Sensor", "bayes_update",
    "check_design", "dense_instance", "generate", "glimpse_map", "load_scenario", "observe_nothing", "save_scenario",
    "scattered_instance", "scenario_from_dict", "scenario_to_dict", "validate_prior",
]
