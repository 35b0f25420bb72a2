"""wheelshimmy: aircraft nose-wheel shimmy with wheel and road irregularities.

The runtime package needs numpy, scipy and numba only; SymPy is used by
``derivation/`` to generate ``wheelshimmy.generated``, matplotlib by figures.
"""
from .params import Parameters, ParameterError

__all__ = ["Parameters", "ParameterError"]
