"""Models: formulations that turn a problem into one solver-neutral BILP specification (eqs. 9-18)."""

from .registry import DEFAULT_FORMULATION, FORMULATIONS, build_spec, for_formulation
from .spec import BILPSpec, ConstraintFamily, ModelSize, VariableBlock

__all__ = ["BILPSpec", "ConstraintFamily", "DEFAULT_FORMULATION", "FORMULATIONS", "ModelSize", "VariableBlock",
           "build_spec", "for_formulation"]
