"""Test configuration: a fixed, derandomized Hypothesis profile ("ci"), so
that the property tests draw the same examples on every run (deterministic
CI); no deadline, because the first example of a test may compile numba
kernels."""
from hypothesis import HealthCheck, settings

settings.register_profile("ci", derandomize=True, max_examples=40, deadline=None,
                          print_blob=True, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ci")
