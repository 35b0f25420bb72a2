"""Test configuration: a fixed, derandomized Hypothesis profile, so that the
property tests draw the same examples on every run (deterministic CI)."""
from hypothesis import HealthCheck, settings

settings.register_profile("ci", derandomize=True, max_examples=40, deadline=None,
                          print_blob=True, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ci")
